// trident register: transform, FRE, outlier and predicted TRE as JSON; bad input named, exit 2.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../../unit/test_files.hpp"
#include "../cli_run.hpp"
#include "trident/registration/paired.hpp"

using trident::test::run;
using trident::test::runStdout;

namespace {

const std::vector<Eigen::Vector3d> kImage = {{-25, 0, 0}, {-20, 18, 4}, {-6, 30, 0}, {9, 29, 5}, {21, 17, -2}, {26, -3, 3}};

Eigen::Isometry3d refToImage() {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()));
    t.pretranslate(Eigen::Vector3d(12, -80, 45));
    return t;
}

std::string csv(const std::vector<Eigen::Vector3d>& points, bool header = true) {
    std::ostringstream s;
    s.precision(12);
    if (header) s << "x,y,z\n# fiducials\n";
    for (const auto& p : points) s << p.x() << "," << p.y() << "," << p.z() << "\n";
    return s.str();
}

std::vector<Eigen::Vector3d> trackerPoints() {
    std::vector<Eigen::Vector3d> out;
    for (const auto& p : kImage) out.push_back(refToImage().inverse() * p);
    return out;
}

}  // namespace

TEST(RegisterCli, PrintsTheTransformFreAndPredictedTre) {
    trident::test::TempDir dir;
    const auto a = dir.write("image.csv", csv(kImage));
    const auto b = dir.write("tracker.csv", csv(trackerPoints(), false));
    const auto r = runStdout("register --image-points " + a.string() + " --tracker-points " + b.string() +
                             " --target 0,20,-15 --target=-22,10,-15 --fle 0.3 --json");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["transform"]["from"], "reference");
    EXPECT_EQ(j["transform"]["to"], "image");
    const Eigen::Matrix4d truth = refToImage().matrix();
    for (int k = 0; k < 16; ++k) EXPECT_NEAR(j["transform"]["matrix"][k].get<double>(), truth(k / 4, k % 4), 1e-6);
    ASSERT_EQ(j["fre_mm"].size(), 6u);
    for (const auto& e : j["fre_mm"]) EXPECT_LT(e.get<double>(), 1e-6);
    EXPECT_LT(j["fre_rms_mm"].get<double>(), 1e-6);
    EXPECT_TRUE(j["outliers"].empty());
    EXPECT_TRUE(j["accepted"].get<bool>());
    EXPECT_EQ(j["parameters"]["fle_mm"], 0.3);
    ASSERT_EQ(j["targets"].size(), 2u);
    EXPECT_NEAR(j["targets"][0]["predicted_tre_mm"].get<double>(),
                trident::registration::predictTre(kImage, Eigen::Vector3d(0, 20, -15), 0.3), 1e-9);
    EXPECT_EQ(j["targets"][1]["point"][0], -22.0);

    const auto text = run("register --image-points " + a.string() + " --tracker-points " + b.string() + " --target 0,20,-15");
    EXPECT_EQ(text.code, 0) << text.out;
    EXPECT_NE(text.out.find("FRE RMS"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("predicted TRE"), std::string::npos) << text.out;
}

TEST(RegisterCli, ExcludesAnOutlierAndFindsTheOrder) {
    trident::test::TempDir dir;
    const auto a = dir.write("image.csv", csv(kImage));
    // Shuffled, and the fiducial that tracker point 1 (perm[4] = 1) touched is 3.3 mm off.
    const std::vector<int> perm = {2, 5, 0, 4, 1, 3};
    std::vector<Eigen::Vector3d> shuffled(6);
    for (std::size_t i = 0; i < perm.size(); ++i) shuffled[static_cast<std::size_t>(perm[i])] = trackerPoints()[i];
    shuffled[1] += refToImage().inverse().linear() * Eigen::Vector3d(2.5, -2, 0.8);
    const auto c = dir.write("shuffled.csv", csv(shuffled));
    auto r = runStdout("register --image-points " + a.string() + " --tracker-points " + c.string() +
                       " --target 0,20,-15 --fle 0.2 --json");
    ASSERT_EQ(r.code, 0) << r.out;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j["accepted"].get<bool>());
    ASSERT_EQ(j["outliers"].size(), 1u) << r.out;
    EXPECT_EQ(j["outliers"][0]["fiducial"], 4);
    EXPECT_EQ(j["outliers"][0]["tracker_point"], 1);
    EXPECT_NEAR(j["outliers"][0]["error_mm"].get<double>(), 3.3, 0.01);
    EXPECT_NE(j["outliers"][0]["reason"].get<std::string>().find("fiducial 5"), std::string::npos);
    EXPECT_EQ(j["fiducials_used"], 5);
    EXPECT_TRUE(j["fre_mm"][4].is_null());
    EXPECT_TRUE(j["correspondence"][4].is_null());
    for (std::size_t i : {0u, 1u, 2u, 3u, 5u}) EXPECT_EQ(j["correspondence"][i], perm[i]);
    // The five others are exact: the registration is the truth, not pulled by the outlier.
    const Eigen::Matrix4d truth = refToImage().matrix();
    for (int k = 0; k < 16; ++k) EXPECT_NEAR(j["transform"]["matrix"][k].get<double>(), truth(k / 4, k % 4), 1e-6);
    EXPECT_LT(j["fre_rms_mm"].get<double>(), 1e-6);
    ASSERT_FALSE(j["before_exclusion"].is_null());
    EXPECT_GT(j["before_exclusion"]["fre_rms_mm"].get<double>(), 1.0);
    EXPECT_GT(j["before_exclusion"]["translation_change_mm"].get<double>(), 0.1);
    std::vector<Eigen::Vector3d> five;
    for (std::size_t i : {0u, 1u, 2u, 3u, 5u}) five.push_back(kImage[i]);
    EXPECT_NEAR(j["targets"][0]["predicted_tre_mm"].get<double>(),
                trident::registration::predictTre(five, Eigen::Vector3d(0, 20, -15), 0.2), 1e-9);

    const auto text = run("register --image-points " + a.string() + " --tracker-points " + c.string() + " --fle 0.2");
    EXPECT_EQ(text.code, 0) << text.out;
    EXPECT_NE(text.out.find("5 of 6 fiducials used"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("fiducial 5: excluded, an outlier 3.300 mm off (tracker point 2)"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("before excluding the outliers"), std::string::npos) << text.out;
}

TEST(RegisterCli, OrderedRefusesAnOrderThatDoesNotFit) {
    trident::test::TempDir dir;
    const auto a = dir.write("image.csv", csv(kImage));
    const std::vector<int> perm = {2, 5, 0, 4, 1, 3};
    std::vector<Eigen::Vector3d> shuffled(6);
    for (std::size_t i = 0; i < perm.size(); ++i) shuffled[static_cast<std::size_t>(perm[i])] = trackerPoints()[i];
    const auto c = dir.write("shuffled.csv", csv(shuffled));
    auto r = runStdout("register --image-points " + a.string() + " --tracker-points " + c.string() + " --ordered --json");
    EXPECT_EQ(r.code, 2) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_FALSE(j["accepted"].get<bool>());
    EXPECT_EQ(j["reason"], "wrong_order");
    EXPECT_FALSE(j.contains("transform"));
    const auto text = run("register --image-points " + a.string() + " --tracker-points " + c.string() + " --ordered");
    EXPECT_EQ(text.code, 2);
    EXPECT_NE(text.out.find("do not fit in the given order"), std::string::npos) << text.out;
    // The same points in the image's order are accepted.
    const auto b = dir.write("tracker.csv", csv(trackerPoints()));
    EXPECT_EQ(run("register --image-points " + a.string() + " --tracker-points " + b.string() + " --ordered").code, 0);
}

TEST(RegisterCli, TheSiteLimitsRefuseAPoorFitAndAFailedVerification) {
    trident::test::TempDir dir;
    const auto a = dir.write("image.csv", csv(kImage));
    auto tracker = trackerPoints();
    tracker[2] += refToImage().inverse().linear() * Eigen::Vector3d(0.5, 0.4, 0);  // 0.64 mm; FRE about 0.5 mm
    const auto b = dir.write("tracker.csv", csv(tracker));
    const auto site = dir.write("site.json", R"({"site": "strict", "registration": {"max_fre_mm": 0.1,
        "max_fiducial_error_mm": 0.3, "max_verification_error_mm": 0.5}})");
    const std::string base = "register --image-points " + a.string() + " --tracker-points " + b.string() + " --fle 0.3";
    auto r = run(base + " --site " + site.string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("registration refused: the fit is beyond the site's limits"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("registration.max_fre_mm 0.1"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("re-touch fiducial 3"), std::string::npos) << r.out;
    auto js = runStdout(base + " --site " + site.string() + " --json");
    EXPECT_EQ(js.code, 2);
    auto j = nlohmann::json::parse(js.out);
    EXPECT_FALSE(j["accepted"].get<bool>());
    EXPECT_EQ(j["reason"], "poor_fit");
    EXPECT_EQ(j["retouch"], nlohmann::json::array({2}));
    EXPECT_GT(j["fit"]["fre_rms_mm"].get<double>(), 0.1);
    // With the default limits the same fit is accepted.
    EXPECT_EQ(run(base).code, 0);

    // A verification landmark (not a fiducial): 0.2 mm off passes, 0.8 mm off raises the alarm.
    const Eigen::Vector3d cusp(3, 15, -10);
    const auto at = [&](const Eigen::Vector3d& err) {
        const Eigen::Vector3d p = refToImage().inverse() * (cusp + err);
        std::ostringstream s;
        s.precision(12);
        s << p.x() << "," << p.y() << "," << p.z();
        return s.str();
    };
    const auto lenient = dir.write("lenient.json", R"({"site": "l", "registration": {"max_verification_error_mm": 0.5}})");
    const std::string verify = base + " --site " + lenient.string() + " --verify-image=3,15,-10 --verify-tracker=";
    js = runStdout(verify + at({0.2, 0, 0}) + " --json");
    ASSERT_EQ(js.code, 0) << js.out;
    j = nlohmann::json::parse(js.out);
    ASSERT_EQ(j["verification"].size(), 1u);
    EXPECT_FALSE(j["verification"][0]["alarm"].get<bool>());
    EXPECT_LT(j["verification"][0]["distance_mm"].get<double>(), 0.5);
    r = run(verify + at({0.8, 0, 0}));
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("verification ALARM: landmark 1"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("registration.max_verification_error_mm"), std::string::npos) << r.out;
    r = run(base + " --verify-image=3,15,-10");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("each --verify-image needs its --verify-tracker"), std::string::npos) << r.out;
    const auto bad_site = dir.write("bad.json", R"({"site": "b", "registration": {"max_fre_mm": -1}})");
    r = run(base + " --site " + bad_site.string());
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("/registration/max_fre_mm"), std::string::npos) << r.out;
}

TEST(RegisterCli, BadInputExitsWithTwoAndSaysWhere) {
    trident::test::TempDir dir;
    const auto a = dir.write("image.csv", csv(kImage));
    const auto bad = dir.write("tracker.csv", "x,y,z\n1,2,3\n4,5\n");
    auto r = run("register --image-points " + a.string() + " --tracker-points " + bad.string());
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("tracker.csv:3"), std::string::npos) << r.out;

    const auto two = dir.write("two.csv", "0,0,0\n10,0,0\n");
    r = run("register --image-points " + two.string() + " --tracker-points " + two.string());
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("need at least 3 fiducials, got 2"), std::string::npos) << r.out;

    const auto line = dir.write("line.csv", "0,0,0\n10,0,0\n20,0,0\n30,0.01,0\n");
    r = run("register --image-points " + line.string() + " --tracker-points " + line.string());
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("collinear"), std::string::npos) << r.out;

    r = run("register --image-points " + a.string() + " --tracker-points " + a.string() + " --target 1,2");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("--target 1"), std::string::npos) << r.out;

    r = run("register --image-points " + (dir.path() / "none.csv").string() + " --tracker-points " + a.string());
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("none.csv"), std::string::npos) << r.out;

    r = run("register --tracker-points " + a.string());
    EXPECT_EQ(r.code, 2);
    r = run("register --help");
    EXPECT_EQ(r.code, 0);
    EXPECT_NE(r.out.find("--image-points"), std::string::npos) << r.out;
}
