#pragma once
// Shared helpers of the camera calibration tests: the BRIEF section 5 rig, images as cv::Mat,
// analytic (noisy) detections of a board in the rig.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <random>

#include "trident/camera/simulated_rig.hpp"
#include "trident/camera_calibration/board.hpp"
#include "trident/sdk/image.hpp"

namespace trident::camera_calibration::test {

inline cv::Mat toMat(const Image& img) {
    return cv::Mat(img.height, img.width, CV_8U, const_cast<std::uint8_t*>(img.bytes.data())).clone();
}

// The board's corners projected through each camera of `rig` at `pose`, with Gaussian pixel noise.
inline std::vector<ViewDetection> syntheticDetections(const camera::CameraRig& rig, const BoardSpec& spec,
                                                      const std::vector<Eigen::Isometry3d>& poses, double noise_px,
                                                      std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, noise_px);
    std::vector<ViewDetection> out;
    const auto corners = boardCorners(spec);
    for (std::size_t v = 0; v < poses.size(); ++v) {
        for (const auto& cam : rig.cameras) {
            ViewDetection d;
            d.camera = cam.name();
            d.view = static_cast<int>(v);
            for (std::size_t k = 0; k < corners.size(); ++k) {
                const Eigen::Vector3d X = poses[v] * Eigen::Vector3d(corners[k].x, corners[k].y, corners[k].z);
                const Eigen::Vector2d px = cam.project(X);
                d.image_points.emplace_back(static_cast<float>(px.x() + n(rng)), static_cast<float>(px.y() + n(rng)));
                d.board_points.push_back(corners[k]);
                d.ids.push_back(static_cast<int>(k));
            }
            out.push_back(std::move(d));
        }
    }
    return out;
}

inline std::map<std::string, cv::Size> rigSizes(const camera::CameraRig& rig) {
    std::map<std::string, cv::Size> s;
    for (const auto& c : rig.cameras) s[c.name()] = cv::Size(c.intrinsics().width, c.intrinsics().height);
    return s;
}

// Rotation angle between two rotations, degrees.
inline double angleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / 3.14159265358979323846;
}

}  // namespace trident::camera_calibration::test
