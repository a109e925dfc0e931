// trident plan: argument errors, and a plan at site 46 of the synthetic jaw phantom (DICOM through the
// dicom_cbct_loader plugin) checked against the phantom's truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "../../unit/test_files.hpp"
#include "../cli_run.hpp"
#include "trident/planning/plan_file.hpp"

using trident::test::run;
using trident::test::runStdout;

namespace {

std::string point(const Eigen::Vector3d& p) {
    std::ostringstream s;
    s.precision(10);
    s << p.x() << "," << p.y() << "," << p.z();
    return s.str();
}

Eigen::Vector3d vec(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

const nlohmann::json* findingOf(const nlohmann::json& plan, const std::string& name, const std::string& text = "") {
    for (const auto& f : plan.at("findings")) {
        if (f.at("name") == name && f.at("message").get<std::string>().find(text) != std::string::npos) return &f;
    }
    return nullptr;
}

}  // namespace

TEST(PlanCli, HelpAndArgumentErrors) {
    auto r = run("plan --help");
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("--plan-in"), std::string::npos) << r.out;
    trident::test::TempDir dir;
    const auto anatomy = dir.write("a.json", "{}");
    // Neither a plan file nor a full new plan.
    r = run("plan --volume " + dir.path().string() + " --anatomy " + anatomy.string() + " --implant GBL-4.1x10");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("--series-uid"), std::string::npos) << r.out;
    // An implant that is not in the library.
    r = run("plan --volume " + dir.path().string() + " --anatomy " + anatomy.string() +
            " --implant NOPE --entry 0,0,0 --apex 0,0,-1 --series-uid 1.2.3");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("unknown implant 'NOPE'"), std::string::npos) << r.out;
    // A malformed point.
    r = run("plan --volume " + dir.path().string() + " --anatomy " + anatomy.string() +
            " --implant GBL-4.1x10 --entry 0,0 --apex 0,0,-1 --series-uid 1.2.3");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("--entry: expected x,y,z"), std::string::npos) << r.out;
    // A bad anatomy file names its field.
    const auto bad = dir.write("bad.json", R"({"teeth": [{"fdi": 45}]})");
    r = run("plan --volume " + dir.path().string() + " --anatomy " + bad.string() +
            " --implant GBL-4.1x10 --entry 0,0,0 --apex 0,0,-1 --series-uid 1.2.3");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("bad.json: /teeth/0/crown_mm: required field is missing"), std::string::npos) << r.out;
    // --plan-in excludes a new plan's options.
    const auto plan = dir.write("p.json", "{}");
    r = run("plan --plan-in " + plan.string() + " --implant GBL-4.1x10 --volume x --anatomy " + anatomy.string());
    EXPECT_EQ(r.code, 2) << r.out;
}

TEST(PlanCli, Site46OfThePhantomAgainstItsTruth) {
    const auto loader = std::filesystem::path(TRIDENT_PLUGIN_DIR) / "dicom_cbct_loader.so";
    if (!std::filesystem::exists(loader)) GTEST_SKIP() << "the dicom_cbct_loader plugin is not built (" << loader << ")";
    trident::test::TempDir dir;
    const auto sim = run("simulate phantom --out " + dir.path().string() + " --voxel 0.5");
    if (sim.code != 0) GTEST_SKIP() << "trident simulate phantom is not available: " << sim.out;
    const auto truth = nlohmann::json::parse(std::ifstream(dir.path() / "truth.json"));

    // The anatomy from the truth: canal and teeth.
    nlohmann::json anatomy{{"nerve_canal_mm", truth.at("canal_path_mm")},
                           {"nerve_canal_radius_mm", truth.at("canal_radius_mm")},
                           {"teeth", truth.at("teeth")}};
    std::ofstream(dir.path() / "anatomy.json") << anatomy.dump();
    const Eigen::Vector3d crest = vec(truth.at("site46").at("crest_mm"));
    const Eigen::Vector3d axis = vec(truth.at("site46").at("axis"));
    const double height = truth.at("site46").at("bone_height_mm").get<double>();
    const std::string uid = truth.at("series_uid");
    const std::string common = " --volume " + (dir.path() / "dicom").string() + " --anatomy " +
                               (dir.path() / "anatomy.json").string();

    // An 8 mm implant from the crest along the ideal axis.
    const auto r = runStdout("plan --implant GBL-4.1x8 --entry=" + point(crest) + " --apex=" + point(crest + axis) +
                             " --series-uid " + uid + common + " --out " + (dir.path() / "plan.json").string() +
                             " --json");
    ASSERT_EQ(r.code, 0) << run("plan --implant GBL-4.1x8 --entry=" + point(crest) + " --apex=" +
                                point(crest + axis) + " --series-uid " + uid + common).out;
    const auto plan = nlohmann::json::parse(r.out);
    EXPECT_EQ(plan.at("series_uid"), uid);
    EXPECT_LT((vec(plan.at("apex_mm")) - (crest + 8 * axis)).norm(), 1e-6);
    // Along the axis the canal's top is `height` below the crest; the canal may pass nearer off the axis.
    const auto* nerve = findingOf(plan, "nerve_distance");
    ASSERT_NE(nerve, nullptr);
    EXPECT_LE(nerve->at("value").get<double>(), height - 8 + 0.05);
    EXPECT_GT(nerve->at("value").get<double>(), height - 8 - 1.5);
    // Neighbours 45 and 47 are reported by FDI.
    EXPECT_NE(findingOf(plan, "tooth_distance", "tooth 45"), nullptr) << plan.dump(1);
    EXPECT_NE(findingOf(plan, "tooth_distance", "tooth 47"), nullptr) << plan.dump(1);
    EXPECT_EQ(findingOf(plan, "apex_in_bone")->at("severity"), "info") << plan.dump(1);
    EXPECT_GT(findingOf(plan, "bone_coverage")->at("value").get<double>(), 0.8) << plan.dump(1);

    // The saved plan is checked again from the file, with the same findings.
    const auto again = runStdout("plan --plan-in " + (dir.path() / "plan.json").string() + common + " --json");
    ASSERT_EQ(again.code, 0);
    EXPECT_EQ(nlohmann::json::parse(again.out).at("findings"), plan.at("findings"));

    // An implant too long for the bone height reaches the canal: the nerve check warns or errors.
    const auto deep = runStdout("plan --implant GBL-4.1x12 --entry=" + point(crest + (height - 12 + 1.0) * axis) +
                                " --apex=" + point(crest + height * axis) + " --series-uid " + uid + common + " --json");
    ASSERT_EQ(deep.code, 0);
    const auto deep_plan = nlohmann::json::parse(deep.out);  // findingOf points into it
    const auto* deep_nerve = findingOf(deep_plan, "nerve_distance");
    ASSERT_NE(deep_nerve, nullptr);
    EXPECT_LT(deep_nerve->at("value").get<double>(), 0.0);
    EXPECT_EQ(deep_nerve->at("severity"), "error");

    // A plan bound to another series is refused, naming both UIDs.
    auto other = trident::planning::loadPlan(dir.path() / "plan.json");
    other.series_uid = "1.2.3.4.5";
    trident::planning::savePlan(other, dir.path() / "other.json");
    const auto refused = run("plan --plan-in " + (dir.path() / "other.json").string() + common);
    EXPECT_EQ(refused.code, 2) << refused.out;
    EXPECT_NE(refused.out.find("1.2.3.4.5"), std::string::npos) << refused.out;
    EXPECT_NE(refused.out.find(uid), std::string::npos) << refused.out;
}
