// Real data: OpenCV's stereo chessboard sample (left01..14, right01..14, no 10; 9 x 6 inner corners,
// 25 mm squares). Single-camera and left/right calibration against a reference computed here with
// OpenCV's own cv::calibrateCamera / cv::stereoCalibrate on the same detections.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sim_helpers.hpp"
#include "trident/camera_calibration/calibration.hpp"

namespace cc = trident::camera_calibration;

namespace {

const std::filesystem::path kDir = std::filesystem::path(TRIDENT_DATA_DIR) / "opencv-chessboard-stereo";

struct StereoData {
    std::vector<std::map<std::string, cv::Mat>> views;
    cv::Size size;
};

StereoData load() {
    StereoData d;
    for (int i = 1; i <= 14; ++i) {
        char name[32];
        std::map<std::string, cv::Mat> v;
        for (const char* side : {"left", "right"}) {
            std::snprintf(name, sizeof name, "%s%02d.jpg", side, i);
            const auto p = kDir / name;
            if (!std::filesystem::exists(p)) continue;
            v[side] = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
            d.size = v[side].size();
        }
        if (!v.empty()) d.views.push_back(v);
    }
    return d;
}

}  // namespace

TEST(RealStereo, MatchesOpenCvReference) {
    if (!std::filesystem::exists(kDir / "left01.jpg")) GTEST_SKIP() << "real data not found in " << kDir;
    const auto data = load();
    ASSERT_EQ(data.views.size(), 13u);
    cc::BoardSpec spec;
    spec.cols = 9;
    spec.rows = 6;
    spec.square_mm = 25;
    std::vector<cc::ViewDetection> dets;
    for (std::size_t v = 0; v < data.views.size(); ++v) {
        for (const auto& [side, img] : data.views[v]) {
            auto d = cc::detectBoard(img, spec);
            if (!d) continue;
            d->camera = side;
            d->view = static_cast<int>(v);
            dets.push_back(*d);
        }
    }
    cc::CalibrationOptions opt;
    opt.world_camera = "left";
    opt.outlier_factor = 1e9;  // keep every view, as the reference does
    opt.huber_px = 1e6;        // plain least squares, as the reference
    opt.fix_k3 = true;
    const std::map<std::string, cv::Size> sizes = {{"left", data.size}, {"right", data.size}};
    const auto cal = cc::calibrateRigFromDetections(dets, sizes, opt);

    // Reference: OpenCV on the same detections, views both cameras saw.
    std::map<std::string, std::map<int, const cc::ViewDetection*>> by;
    for (const auto& d : dets) by[d.camera][d.view] = &d;
    cv::Mat K[2], D[2];
    double mono_rms[2];
    const char* sides[2] = {"left", "right"};
    for (int s = 0; s < 2; ++s) {
        std::vector<std::vector<cv::Point3f>> obj;
        std::vector<std::vector<cv::Point2f>> img;
        for (const auto& [v, d] : by[sides[s]]) obj.push_back(d->board_points), img.push_back(d->image_points);
        std::vector<cv::Mat> r, t;
        mono_rms[s] = cv::calibrateCamera(obj, img, data.size, K[s], D[s], r, t, cv::CALIB_FIX_K3);
        std::cout << sides[s] << ": " << obj.size() << " views, OpenCV RMS " << mono_rms[s] << " px, ours (Zhang) "
                  << cal.report.zhang_rms_px.at(sides[s]) << " px, ours (BA) " << cal.report.camera_rms_px.at(sides[s])
                  << " px\n";
        EXPECT_NEAR(cal.report.zhang_rms_px.at(sides[s]), mono_rms[s], 1e-6);
        EXPECT_GE(obj.size(), 12u);
    }
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> il, ir;
    for (const auto& [v, d] : by["left"]) {
        if (!by["right"].count(v)) continue;
        obj.push_back(d->board_points);
        il.push_back(d->image_points);
        ir.push_back(by["right"][v]->image_points);
    }
    cv::Mat R, T, E, F;
    const double stereo_rms = cv::stereoCalibrate(obj, il, ir, K[0], D[0], K[1], D[1], data.size, R, T, E, F,
                                                  cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_K3,
                                                  cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-10));
    const auto& right = cal.rig.at("right");
    Eigen::Matrix3d Rref;
    Eigen::Vector3d Tref;
    for (int i = 0; i < 3; ++i) {
        Tref(i) = T.at<double>(i);
        for (int j = 0; j < 3; ++j) Rref(i, j) = R.at<double>(i, j);
    }
    std::cout << "stereo: " << obj.size() << " shared views, OpenCV RMS " << stereo_rms << " px, ours (BA) "
              << cal.report.ba_rms_px << " px; baseline OpenCV " << Tref.norm() << " mm, ours " << right.t().norm()
              << " mm; rotation difference " << cc::test::angleDeg(Rref, right.R()) << " deg\n";
    // The joint adjustment minimises the same squared error as stereoCalibrate (over every view):
    // its RMS is no worse than the reference's, up to a small tolerance.
    EXPECT_LT(cal.report.ba_rms_px, stereo_rms * 1.02 + 0.005);
    EXPECT_NEAR(right.t().norm() / Tref.norm(), 1.0, 0.01);
    EXPECT_LT(cc::test::angleDeg(Rref, right.R()), 0.2);
    EXPECT_TRUE(cal.rig.at("left").R().isIdentity(0));
    EXPECT_LT(cal.report.ba_rms_px, 0.5);
}
