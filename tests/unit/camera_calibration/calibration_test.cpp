// The calibration pipeline on analytic detections (fast): accuracy with known noise, refusals,
// outlier views dropped and named, coverage warnings, YAML round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>

#include "sim_helpers.hpp"
#include "trident/camera_calibration/board_target.hpp"
#include "trident/camera_calibration/calibration.hpp"

namespace cc = trident::camera_calibration;
namespace image_simulation = trident::image_simulation;
using cc::test::angleDeg;

namespace {

struct Fixture {
    trident::camera::CameraRig rig = trident::camera::makeSimulatedRig();
    cc::BoardSpec spec;
    std::vector<Eigen::Isometry3d> poses;
    Fixture(int n, std::uint64_t seed) {
        poses = image_simulation::boardPosesForCalibration(rig, cc::planarTarget(spec), n, seed);
    }
};

}  // namespace

// Analytic detections with 0.05 px noise per axis (about what the rendered boards give), 15 views.
// The principal point and the rotation trade against each other; over seeds their errors reach
// ~2 px and ~0.05 deg (see DISABLED_SeedSweep), hence the limits below.
TEST(Calibration, RecoversTheRigFromNoisyDetections) {
    Fixture f(15, 5);
    const auto dets = cc::test::syntheticDetections(f.rig, f.spec, f.poses, 0.05, 11);
    const auto cal = cc::calibrateRigFromDetections(dets, cc::test::rigSizes(f.rig));
    ASSERT_EQ(cal.rig.cameras.size(), 3u);
    for (const auto& truth : f.rig.cameras) {
        const auto& c = cal.rig.at(truth.name());
        std::cout << truth.name() << ": fx " << 100 * (c.K()(0, 0) / truth.K()(0, 0) - 1) << "%, cx "
                  << c.K()(0, 2) - truth.K()(0, 2) << " px, cy " << c.K()(1, 2) - truth.K()(1, 2) << " px, R "
                  << angleDeg(c.R(), truth.R()) << " deg, RMS " << cal.report.camera_rms_px.at(truth.name()) << " px\n";
        EXPECT_NEAR(c.K()(0, 0) / truth.K()(0, 0), 1.0, 0.002) << truth.name();
        EXPECT_NEAR(c.K()(0, 2), truth.K()(0, 2), 3.0) << truth.name();
        EXPECT_NEAR(c.K()(1, 2), truth.K()(1, 2), 3.0) << truth.name();
        EXPECT_LT(angleDeg(c.R(), truth.R()), 0.07) << truth.name();
        // RMS of a 2-D error with sigma 0.05 px per axis: 0.05 sqrt(2).
        EXPECT_NEAR(cal.report.camera_rms_px.at(truth.name()), 0.05 * std::sqrt(2.0), 0.01) << truth.name();
    }
    EXPECT_TRUE(cal.rig.at("middle").R().isIdentity(0) && cal.rig.at("middle").t().isZero(0));
    const double b_true = (f.rig.at("right").center() - f.rig.at("left").center()).norm();
    const double b = (cal.rig.at("right").center() - cal.rig.at("left").center()).norm();
    EXPECT_NEAR(b / b_true, 1.0, 0.001);
    EXPECT_TRUE(cal.report.dropped_views.empty());
    EXPECT_EQ(cal.report.views_used, 15);
    EXPECT_EQ(cal.report.view_rms_px.at("left").size(), 15u);
}

TEST(Calibration, RefusesTooFewViewsWithTheReason) {
    Fixture f(4, 6);
    const auto dets = cc::test::syntheticDetections(f.rig, f.spec, f.poses, 0.1, 12);
    try {
        cc::calibrateRigFromDetections(dets, cc::test::rigSizes(f.rig));
        FAIL() << "calibration with 4 views was accepted";
    } catch (const cc::CalibrationRefused& e) {
        EXPECT_NE(std::string(e.what()).find("4 usable board views, at least 6"), std::string::npos) << e.what();
    }
}

TEST(Calibration, RefusesWithoutTheWorldCamera) {
    Fixture f(8, 7);
    auto dets = cc::test::syntheticDetections(f.rig, f.spec, f.poses, 0.1, 13);
    std::erase_if(dets, [](const cc::ViewDetection& d) { return d.camera == "middle"; });
    EXPECT_THROW(cc::calibrateRigFromDetections(dets, cc::test::rigSizes(f.rig)), cc::CalibrationRefused);
}

TEST(Calibration, RefusesCamerasThatShareTooFewViews) {
    Fixture f(10, 8);
    auto dets = cc::test::syntheticDetections(f.rig, f.spec, f.poses, 0.1, 14);
    // The left camera sees views 0-7, the middle camera only 6-9: two shared views.
    std::erase_if(dets, [](const cc::ViewDetection& d) {
        return (d.camera == "left" && d.view >= 8) || (d.camera == "middle" && d.view < 6) ||
               (d.camera == "right" && d.view < 4);
    });
    cc::CalibrationOptions opt;
    opt.min_views = 4;
    try {
        cc::calibrateRigFromDetections(dets, cc::test::rigSizes(f.rig), opt);
        FAIL() << "accepted";
    } catch (const cc::CalibrationRefused& e) {
        EXPECT_NE(std::string(e.what()).find("camera left shares 2 usable board views with middle"), std::string::npos)
            << e.what();
    }
}

TEST(Calibration, DropsAndNamesAnOutlierView) {
    Fixture f(12, 9);
    auto dets = cc::test::syntheticDetections(f.rig, f.spec, f.poses, 0.1, 15);
    std::mt19937_64 rng(3);
    std::normal_distribution<float> n(0.0f, 4.0f);
    for (auto& d : dets) {
        if (d.camera == "left" && d.view == 5)
            for (auto& p : d.image_points) p += cv::Point2f(n(rng), n(rng));
    }
    const auto cal = cc::calibrateRigFromDetections(dets, cc::test::rigSizes(f.rig));
    ASSERT_EQ(cal.report.dropped_views.size(), 1u);
    EXPECT_EQ(cal.report.dropped_views[0].rfind("view 5 in left: RMS", 0), 0u) << cal.report.dropped_views[0];
    EXPECT_TRUE(std::isnan(cal.report.view_rms_px.at("left")[5]));
    EXPECT_FALSE(std::isnan(cal.report.view_rms_px.at("middle")[5]));
    EXPECT_LT(cal.report.camera_rms_px.at("left"), 0.15);
    EXPECT_NEAR(cal.rig.at("left").K()(0, 0) / f.rig.at("left").K()(0, 0), 1.0, 0.002);
}

TEST(Calibration, WarnsWhenBoardsCoverLittleOfTheImageOrDepth) {
    trident::camera::CameraRig rig = trident::camera::makeSimulatedRig();
    cc::BoardSpec spec;
    image_simulation::PoseSpreadSpec narrow;
    narrow.depth_min_mm = 880;
    narrow.depth_max_mm = 920;
    narrow.max_tilt_deg = 30;
    const auto poses = image_simulation::boardPosesForCalibration(rig, cc::planarTarget(spec), 10, 4, narrow);
    // Small lateral spread: keep the boards near the image centre.
    std::vector<Eigen::Isometry3d> central;
    for (auto p : poses) {
        p.translation().x() *= 0.2;
        p.translation().y() *= 0.2;
        central.push_back(p);
    }
    const auto dets = cc::test::syntheticDetections(rig, spec, central, 0.1, 16);
    const auto cal = cc::calibrateRigFromDetections(dets, cc::test::rigSizes(rig));
    bool depth = false, image = false;
    for (const auto& w : cal.report.warnings) {
        depth = depth || w.find("of the working depth") != std::string::npos;
        image = image || w.find("of the image") != std::string::npos;
    }
    EXPECT_TRUE(depth);
    EXPECT_TRUE(image);
    EXPECT_LT(cal.report.depth_max_seen_mm - cal.report.depth_min_seen_mm, 300.0);
}

TEST(OpenCvYaml, RoundTrip) {
    const auto rig = trident::camera::makeSimulatedRig();
    const auto p = std::filesystem::temp_directory_path() / ("trident_cc_" + std::to_string(::getpid()) + ".yml");
    cc::saveOpenCvYaml(rig, p);
    const auto back = cc::loadOpenCvYaml(p);
    ASSERT_EQ(back.cameras.size(), 3u);
    for (const auto& c : rig.cameras) {
        const auto& b = back.at(c.name());
        EXPECT_TRUE(b.K().isApprox(c.K(), 1e-12));
        EXPECT_TRUE(b.R().isApprox(c.R(), 1e-12));
        EXPECT_LT((b.t() - c.t()).norm(), 1e-9);
        for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(b.intrinsics().dist[k], c.intrinsics().dist[k]);
        EXPECT_EQ(b.intrinsics().width, 2048);
        EXPECT_EQ(b.intrinsics().height, 1088);
    }
    EXPECT_EQ(back.cameras[1].name(), "middle");
    // A damaged file names the field.
    std::string text;
    {
        std::ifstream in(p);
        text.assign(std::istreambuf_iterator<char>(in), {});
    }
    const auto pos = text.find("left_R:");
    ASSERT_NE(pos, std::string::npos);
    std::ofstream(p) << text.substr(0, pos);  // truncated: left_R and all after it missing
    try {
        cc::loadOpenCvYaml(p);
        FAIL() << "truncated YAML accepted";
    } catch (const trident::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("left_R"), std::string::npos) << e.what();
    }
    std::filesystem::remove(p);
    EXPECT_THROW(cc::loadOpenCvYaml(p), trident::ConfigError);
}

TEST(Report, JsonHasTheFigures) {
    Fixture f(8, 10);
    const auto cal = cc::calibrateRigFromDetections(cc::test::syntheticDetections(f.rig, f.spec, f.poses, 0.1, 17),
                                                    cc::test::rigSizes(f.rig));
    const auto j = cc::toJson(cal.report);
    EXPECT_EQ(j.at("views_used").get<int>(), 8);
    EXPECT_EQ(j.at("view_rms_px").at("right").size(), 8u);
    EXPECT_NEAR(j.at("ba_rms_px").get<double>(), cal.report.ba_rms_px, 1e-12);
    EXPECT_TRUE(j.at("camera_rms_px").contains("middle"));
}

// Spread of the errors over seeds (diagnostic; run with --gtest_also_run_disabled_tests).
TEST(Calibration, DISABLED_SeedSweep) {
    for (int n : {12, 15, 20}) {
        for (std::uint64_t seed = 1; seed <= 5; ++seed) {
            Fixture f(n, seed);
            const auto dets = cc::test::syntheticDetections(f.rig, f.spec, f.poses, 0.1, seed + 100);
            const auto cal = cc::calibrateRigFromDetections(dets, cc::test::rigSizes(f.rig));
            double worst_c = 0, worst_r = 0, worst_f = 0;
            for (const auto& t : f.rig.cameras) {
                const auto& c = cal.rig.at(t.name());
                worst_f = std::max(worst_f, std::abs(c.K()(0, 0) / t.K()(0, 0) - 1));
                worst_c = std::max({worst_c, std::abs(c.K()(0, 2) - t.K()(0, 2)), std::abs(c.K()(1, 2) - t.K()(1, 2))});
                worst_r = std::max(worst_r, angleDeg(c.R(), t.R()));
            }
            std::cout << "views " << n << " seed " << seed << ": worst fx " << 100 * worst_f << "%, c " << worst_c
                      << " px, R " << worst_r << " deg, coverage left " << cal.report.image_coverage.at("left") << "\n";
        }
    }
}
