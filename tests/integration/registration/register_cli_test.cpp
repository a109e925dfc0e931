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
    EXPECT_TRUE(j["outlier"].is_null());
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

TEST(RegisterCli, FlagsAnOutlierAndFindsTheOrderWhenAsked) {
    trident::test::TempDir dir;
    const auto a = dir.write("image.csv", csv(kImage));
    auto tracker = trackerPoints();
    tracker[4] += Eigen::Vector3d(2.5, -2, 1);
    const auto b = dir.write("tracker.csv", csv(tracker));
    auto r = runStdout("register --image-points " + a.string() + " --tracker-points " + b.string() + " --fle 0.2 --json");
    ASSERT_EQ(r.code, 0) << r.out;
    auto j = nlohmann::json::parse(r.out);
    ASSERT_FALSE(j["outlier"].is_null()) << r.out;
    EXPECT_EQ(j["outlier"]["index"], 4);
    EXPECT_NE(j["outlier"]["reason"].get<std::string>().find("fiducial 5"), std::string::npos);

    const std::vector<int> perm = {2, 5, 0, 4, 1, 3};
    auto shuffled = trackerPoints();
    for (std::size_t i = 0; i < perm.size(); ++i) shuffled[static_cast<std::size_t>(perm[i])] = trackerPoints()[i];
    const auto c = dir.write("shuffled.csv", csv(shuffled));
    r = runStdout("register --image-points " + a.string() + " --tracker-points " + c.string() + " --find-correspondence --json");
    ASSERT_EQ(r.code, 0) << r.out;
    j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["correspondence"].get<std::vector<int>>(), perm);
    EXPECT_LT(j["fre_rms_mm"].get<double>(), 1e-6);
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
