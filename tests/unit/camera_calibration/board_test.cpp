// Board files, corner layout, and detection of rendered boards against their true projections.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sim_helpers.hpp"
#include "trident/camera_calibration/board_target.hpp"

namespace cc = trident::camera_calibration;
namespace image_simulation = trident::image_simulation;

namespace {

std::filesystem::path writeTemp(const std::string& name, const std::string& text) {
    const auto p = std::filesystem::temp_directory_path() / ("trident_cc_" + std::to_string(::getpid()) + "_" + name);
    std::ofstream(p) << text;
    return p;
}

std::string errorOf(const std::string& json) {
    const auto p = writeTemp("board.json", json);
    try {
        cc::loadBoardSpec(p);
    } catch (const trident::ConfigError& e) {
        std::filesystem::remove(p);
        return e.what();
    }
    std::filesystem::remove(p);
    return "";
}

// Detected corners against the true (distorted) projections of the board's corners.
double detectionRms(const cc::BoardSpec& spec, const trident::camera::CameraModel& cam, const cv::Mat& image,
                    const Eigen::Isometry3d& pose, std::size_t& found) {
    const auto det = cc::detectBoard(image, spec);
    found = det ? det->image_points.size() : 0;
    if (!det) return 1e9;
    double ss = 0;
    for (std::size_t k = 0; k < det->image_points.size(); ++k) {
        const auto& b = det->board_points[k];
        const Eigen::Vector2d truth = cam.project(pose * Eigen::Vector3d(b.x, b.y, b.z));
        ss += (truth - Eigen::Vector2d(det->image_points[k].x, det->image_points[k].y)).squaredNorm();
    }
    return std::sqrt(ss / det->image_points.size());
}

}  // namespace

TEST(BoardSpec, ReadsAndValidates) {
    const auto p = writeTemp("ok.json", R"({"kind": "charuco", "cols": 10, "rows": 7, "square_mm": 20, "marker_mm": 15})");
    const auto s = cc::loadBoardSpec(p);
    std::filesystem::remove(p);
    EXPECT_EQ(s.kind, cc::BoardSpec::Kind::CHARUCO);
    EXPECT_EQ(s.cols, 10);
    EXPECT_EQ(s.dictionary, "DICT_4X4_50");
    EXPECT_EQ(cc::boardCorners(s).size(), 9u * 6u);

    EXPECT_NE(errorOf(R"({"kind": "circles", "cols": 9, "rows": 6, "square_mm": 20})").find("/kind"), std::string::npos);
    EXPECT_NE(errorOf(R"({"kind": "chessboard", "cols": 8, "rows": 6, "square_mm": 20})").find("cols + rows must be odd"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"kind": "charuco", "cols": 10, "rows": 7, "square_mm": 20})").find("marker_mm"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"kind": "charuco", "cols": 10, "rows": 7, "square_mm": 20, "marker_mm": 25})")
                  .find("smaller than square_mm"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"kind": "charuco", "cols": 10, "rows": 7, "square_mm": 20, "marker_mm": 15, "dictionary": "X"})")
                  .find("unknown ArUco dictionary"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"kind": "chessboard", "cols": 9, "rows": 6, "square_mm": 20, "colour": 1})").find("colour"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"kind": "chessboard", "cols": 9, "rows": 6})").find("square_mm"), std::string::npos);
}

TEST(BoardSpec, JsonRoundTrip) {
    cc::BoardSpec s;
    s.kind = cc::BoardSpec::Kind::CHARUCO;
    s.cols = 8;
    s.rows = 5;
    s.square_mm = 25;
    s.marker_mm = 18;
    s.dictionary = "DICT_5X5_100";
    const auto p = std::filesystem::temp_directory_path() / ("trident_cc_rt_" + std::to_string(::getpid()) + ".json");
    cc::saveBoardSpec(s, p);
    const auto r = cc::loadBoardSpec(p);
    std::filesystem::remove(p);
    EXPECT_EQ(r.kind, s.kind);
    EXPECT_EQ(r.cols, 8);
    EXPECT_EQ(r.rows, 5);
    EXPECT_DOUBLE_EQ(r.marker_mm, 18);
    EXPECT_EQ(r.dictionary, "DICT_5X5_100");
}

// A rendered chessboard, seen turned by 180 degrees and tilted, is found with its corners in the
// board's own order (corner 0 at the dark diagonal square) and within 0.15 px of the truth.
TEST(BoardDetection, RenderedChessboardMatchesTruthInOrder) {
    const auto rig = trident::camera::makeSimulatedRig();
    cc::BoardSpec spec;  // 9 x 6, 20 mm
    const auto target = cc::planarTarget(spec);
    for (double roll_deg : {0.0, 180.0, 90.0}) {
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.linear() = (Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()) *
                         Eigen::AngleAxisd(roll_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()))
                            .toRotationMatrix();
        pose.translation() = Eigen::Vector3d(10, -5, 850) - pose.linear() * Eigen::Vector3d(80, 50, 0);
        const auto images = image_simulation::renderTarget(rig, target, pose, 7);
        for (const auto& cam : rig.cameras) {
            std::size_t found = 0;
            const double rms = detectionRms(spec, cam, cc::test::toMat(images.at(cam.name())), pose, found);
            EXPECT_EQ(found, 54u) << cam.name() << " roll " << roll_deg;
            EXPECT_LT(rms, 0.15) << cam.name() << " roll " << roll_deg;
        }
    }
}

TEST(BoardDetection, RenderedCharucoMatchesTruth) {
    const auto rig = trident::camera::makeSimulatedRig();
    cc::BoardSpec spec;
    spec.kind = cc::BoardSpec::Kind::CHARUCO;
    spec.cols = 10;
    spec.rows = 7;
    spec.square_mm = 20;
    spec.marker_mm = 15;
    const auto target = cc::planarTarget(spec);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, 1, 0).normalized()).toRotationMatrix();
    pose.translation() = Eigen::Vector3d(0, 10, 1000) - pose.linear() * Eigen::Vector3d(100, 70, 0);
    const auto images = image_simulation::renderTarget(rig, target, pose, 3);
    for (const auto& cam : rig.cameras) {
        std::size_t found = 0;
        const double rms = detectionRms(spec, cam, cc::test::toMat(images.at(cam.name())), pose, found);
        EXPECT_GE(found, 45u) << cam.name();
        EXPECT_LT(rms, 0.2) << cam.name();
    }
}

TEST(BoardDetection, NoBoardNoDetection) {
    cv::Mat blank(480, 640, CV_8U, cv::Scalar(12));
    EXPECT_FALSE(cc::detectBoard(blank, cc::BoardSpec{}).has_value());
    EXPECT_FALSE(cc::detectBoard(cv::Mat(), cc::BoardSpec{}).has_value());
}
