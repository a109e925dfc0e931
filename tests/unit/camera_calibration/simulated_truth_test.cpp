// End to end on rendered images: boards rendered by the image simulator in the BRIEF section 5 rig,
// detected, calibrated; the recovered intrinsics and extrinsics against the simulator's truth.
#include <gtest/gtest.h>

#include <iostream>

#include "sim_helpers.hpp"
#include "trident/camera_calibration/board_target.hpp"
#include "trident/camera_calibration/calibration.hpp"

namespace cc = trident::camera_calibration;
namespace image_simulation = trident::image_simulation;
using cc::test::angleDeg;

namespace {

void checkAgainstTruth(const cc::BoardSpec& spec, int n_views, std::uint64_t seed, const std::string& label) {
    const auto rig = trident::camera::makeSimulatedRig();
    const auto target = cc::planarTarget(spec);
    const auto poses = image_simulation::boardPosesForCalibration(rig, target, n_views, seed);
    std::vector<std::map<std::string, cv::Mat>> views;
    for (std::size_t v = 0; v < poses.size(); ++v) {
        std::map<std::string, cv::Mat> m;
        for (const auto& [name, img] : image_simulation::renderTarget(rig, target, poses[v], seed * 1000 + v))
            m[name] = cc::test::toMat(img);
        views.push_back(std::move(m));
    }
    const auto cal = cc::calibrateRig(views, spec);
    ASSERT_EQ(cal.rig.cameras.size(), 3u);
    std::cout << label << ": " << cal.report.views_used << " views, BA RMS " << cal.report.ba_rms_px << " px\n";
    for (const auto& truth : rig.cameras) {
        const auto& c = cal.rig.at(truth.name());
        const double dfx = c.K()(0, 0) / truth.K()(0, 0) - 1, dfy = c.K()(1, 1) / truth.K()(1, 1) - 1;
        const double dcx = c.K()(0, 2) - truth.K()(0, 2), dcy = c.K()(1, 2) - truth.K()(1, 2);
        const double dR = angleDeg(c.R(), truth.R());
        std::cout << "  " << truth.name() << ": fx " << 100 * dfx << "%, fy " << 100 * dfy << "%, cx " << dcx
                  << " px, cy " << dcy << " px, R " << dR << " deg, k1 " << c.intrinsics().dist[0] << " (true "
                  << truth.intrinsics().dist[0] << "), RMS " << cal.report.camera_rms_px.at(truth.name()) << " px\n";
        EXPECT_LT(std::abs(dfx), 0.002) << label << " " << truth.name();
        EXPECT_LT(std::abs(dfy), 0.002) << label << " " << truth.name();
        EXPECT_LT(std::abs(dcx), 2.0) << label << " " << truth.name();
        EXPECT_LT(std::abs(dcy), 2.0) << label << " " << truth.name();
        EXPECT_LT(dR, 0.05) << label << " " << truth.name();
        EXPECT_LT(cal.report.camera_rms_px.at(truth.name()), 0.3) << label << " " << truth.name();
    }
    for (const char* side : {"left", "right"}) {
        const double b_true = (rig.at(side).center() - rig.at("middle").center()).norm();
        const double b = (cal.rig.at(side).center() - cal.rig.at("middle").center()).norm();
        std::cout << "  baseline middle-" << side << ": " << b << " mm (true " << b_true << "), "
                  << 100 * (b / b_true - 1) << "%\n";
        EXPECT_LT(std::abs(b / b_true - 1), 0.001) << label << " " << side;
    }
    EXPECT_TRUE(cal.report.dropped_views.empty()) << cal.report.dropped_views.front();
}

}  // namespace

TEST(SimulatedTruth, Chessboard) {
    cc::BoardSpec spec;  // 9 x 6 inner corners, 20 mm squares
    checkAgainstTruth(spec, 12, 21, "chessboard");
}

TEST(SimulatedTruth, Charuco) {
    cc::BoardSpec spec;
    spec.kind = cc::BoardSpec::Kind::CHARUCO;
    spec.cols = 10;
    spec.rows = 7;
    spec.square_mm = 20;
    spec.marker_mm = 15;
    checkAgainstTruth(spec, 12, 22, "charuco");
}
