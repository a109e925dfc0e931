// `trident register --trace` and `trident case register --trace` on a written CBCT phantom with the
// simulator's held-out trace of its teeth: the registration at the implant site against the truth, the
// case step recorded from the case's own image, and a trace of one tooth refused and never recorded.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../../unit/test_files.hpp"
#include "../cli_run.hpp"
#include "trident/phantom/phantom.hpp"
#include "trident/phantom/trace.hpp"

using nlohmann::json;
using trident::test::runStdout;

namespace {

struct TraceFixture {
    trident::test::TempDir dir;
    trident::phantom::PhantomTruth truth;
    Eigen::Isometry3d reference_to_image = trident::phantom::randomPose(11);

    TraceFixture() {
        trident::phantom::PhantomOptions o;
        o.voxel_mm = 0.4;
        const auto ph = trident::phantom::generateJawPhantom(o);
        trident::phantom::writePhantom(ph, dir.path() / "phantom");
        truth = ph.truth;
    }
    std::filesystem::path dicom() const { return dir.path() / "phantom" / "dicom"; }

    static std::string csv(const std::vector<Eigen::Vector3d>& points) {
        std::ostringstream s;
        s.precision(17);
        for (const auto& p : points) s << p.x() << "," << p.y() << "," << p.z() << "\n";
        return s.str();
    }
    // Writes the trace and its coarse landmarks (image, tracker); returns the command's file options.
    std::string traceFiles(const std::string& name, trident::phantom::TraceSimulationOptions o) const {
        o.reference_to_image = reference_to_image;
        const auto t = trident::phantom::simulateTrace(truth, o);
        return " --trace " + dir.write(name + "_trace.csv", csv(t.points_reference)).string() +
               " --image-points " + dir.write(name + "_image.csv", csv(t.landmarks_image)).string() +
               " --tracker-points " + dir.write(name + "_tracker.csv", csv(t.landmarks_reference)).string();
    }
    // Distance at the implant site between where a registration puts it and where it is.
    double errorAtSite(const json& transform) const {
        Eigen::Matrix4d m;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) m(r, c) = transform.at("matrix").at(static_cast<std::size_t>(4 * r + c)).get<double>();
        const Eigen::Vector3d site = truth.site46_crest_mm;
        const Eigen::Vector3d in_reference = reference_to_image.inverse() * site;
        return ((m * in_reference.homogeneous()).head<3>() - site).norm();
    }
};

const TraceFixture& fixture() {
    static const TraceFixture f;
    return f;
}

}  // namespace

TEST(TraceCli, RegisterTracesTheTeethToTheTruthAtTheImplantSite) {
    const auto& f = fixture();
    const auto r = runStdout("register --json --volume " + f.dicom().string() + f.traceFiles("good", {}) +
                             " --target " + std::to_string(f.truth.site46_crest_mm.x()) + "," +
                             std::to_string(f.truth.site46_crest_mm.y()) + "," +
                             std::to_string(f.truth.site46_crest_mm.z()));
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = json::parse(r.out);
    EXPECT_EQ(j.at("transform").at("from"), "reference");
    EXPECT_EQ(j.at("transform").at("to"), "image");
    EXPECT_LT(j.at("surface_rms_mm").get<double>(), 0.15);
    EXPECT_EQ(j.at("points_used").get<int>() + j.at("points_rejected").get<int>(), 600);
    // The trace method's worst case at the site over 20 seeds (unit test TraceRegistration.AccurateAtTheImplantSiteOverSeeds).
    EXPECT_LT(f.errorAtSite(j.at("transform")), 0.2);
    ASSERT_EQ(j.at("targets").size(), 1u);
    EXPECT_GT(j.at("targets").at(0).at("predicted_tre_mm").get<double>(), 0.0);
}

TEST(TraceCli, CaseRegisterMatchesTheTraceToTheCasesImageAndRecordsOnlyAnAcceptedFit) {
    const auto& f = fixture();
    const auto case_dir = f.dir.path() / "case";
    const auto image = f.dir.write("load_image.json", json{{"series", json::array({{{"series_uid", f.truth.series_uid}}})},
                                                         {"dicom_dir", f.dicom().string()}}
                                                        .dump());
    ASSERT_EQ(runStdout("case record " + case_dir.string() + " load_image " + image.string()).code, 0);
    const json identity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    const auto pointer = f.dir.write("pointer.json", json{{"name", "pointer"}, {"tool", "handpiece"},
                                                          {"tip_mm", {0.0, 0.0, 100.0}}, {"axis", {0.0, 0.0, 1.0}},
                                                          {"drill_model_to_tool", identity},
                                                          {"drill_lengths_mm", json::array()}}
                                                         .dump());
    ASSERT_EQ(runStdout("case record " + case_dir.string() + " calibrate_instrument " + pointer.string()).code, 0);

    // One flat tooth surface: refused with the reason, nothing recorded.
    trident::phantom::TraceSimulationOptions one_tooth;
    one_tooth.teeth = {47};
    one_tooth.flat = true;
    const auto refused = trident::test::run("case register " + case_dir.string() + f.traceFiles("flat", one_tooth));
    EXPECT_EQ(refused.code, 2) << refused.out;
    EXPECT_NE(refused.out.find("registration refused (not recorded)"), std::string::npos) << refused.out;
    EXPECT_FALSE(std::filesystem::exists(case_dir / "register.json"));

    // --volume defaults to the case's loaded image; the trace method is chosen for a trace.
    const auto r = runStdout("case register " + case_dir.string() + f.traceFiles("good", {}));
    ASSERT_EQ(r.code, 0) << r.out;
    std::ifstream in(case_dir / "register.json");
    const auto recorded = json::parse(in);
    EXPECT_EQ(recorded.at("plugin"), "trace_registration");
    EXPECT_LT(f.errorAtSite(recorded.at("transform")), 0.2);

    // Without a loaded image or --volume, the trace has nothing to be matched to.
    const auto bare = trident::test::run("case register " + (f.dir.path() / "bare").string() + f.traceFiles("bare", {}));
    EXPECT_EQ(bare.code, 2) << bare.out;
    EXPECT_NE(bare.out.find("--volume"), std::string::npos) << bare.out;
}
