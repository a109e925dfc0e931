#pragma once
// One calibrated camera: intrinsics (intrinsics.hpp) and extrinsics x_cam = R * X_world + t (mm),
// paper eqs. 1-3. Camera axes: the camera looks along +z, x points right and y down in the image.
#include <Eigen/Core>
#include <string>

#include "trident/camera/intrinsics.hpp"

namespace trident::camera {

class CameraModel {
public:
    using Jacobian = Eigen::Matrix<double, 2, 3>;  // d pixel / d X_world, px per mm

    CameraModel() = default;
    CameraModel(std::string name, Intrinsics intrinsics, const Eigen::Matrix3d& R, const Eigen::Vector3d& t);

    const std::string& name() const noexcept { return name_; }
    const Intrinsics& intrinsics() const noexcept { return intrinsics_; }
    const Eigen::Matrix3d& K() const noexcept { return intrinsics_.K; }
    const Eigen::Matrix3d& R() const noexcept { return R_; }
    const Eigen::Vector3d& t() const noexcept { return t_; }

    Eigen::Vector3d toCamera(const Eigen::Vector3d& X_world) const { return R_ * X_world + t_; }
    // Optical centre in the world frame: C = -R^T t.
    Eigen::Vector3d center() const { return -R_.transpose() * t_; }
    // 3x4 projection matrix K [R | t] for IDEAL (undistorted) pixels.
    Eigen::Matrix<double, 3, 4> projectionMatrix() const;

    // World point -> distorted pixel (what the sensor sees). Meaningful only if isInFront(X).
    Eigen::Vector2d project(const Eigen::Vector3d& X_world) const;
    // Same, with the analytic Jacobian d pixel / d X_world.
    Eigen::Vector2d project(const Eigen::Vector3d& X_world, Jacobian& jacobian) const;
    // World point -> ideal (undistorted) pixel, K * (x', y', 1).
    Eigen::Vector2d projectIdeal(const Eigen::Vector3d& X_world) const;

    // Distorted pixel -> ideal pixel (iterative inversion of the lens model).
    Eigen::Vector2d undistortPixel(const Eigen::Vector2d& distorted_px) const;
    // Ideal pixel -> distorted pixel.
    Eigen::Vector2d distortPixel(const Eigen::Vector2d& ideal_px) const;
    // Distorted pixel -> (x', y', 1): the viewing ray in the camera frame, not unit length.
    Eigen::Vector3d normalizedRay(const Eigen::Vector2d& distorted_px) const;
    // Distorted pixel -> unit direction of the viewing ray in the world frame.
    Eigen::Vector3d worldRay(const Eigen::Vector2d& distorted_px) const;

    // Depth along the optical axis (z in the camera frame) greater than min_depth_mm.
    bool isInFront(const Eigen::Vector3d& X_world, double min_depth_mm = 0.0) const;
    // Pixel inside the image (see the convention in intrinsics.hpp), at least margin_px from its border.
    bool isInImage(const Eigen::Vector2d& px, double margin_px = 0.0) const;

private:
    std::string name_;
    Intrinsics intrinsics_;
    Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t_ = Eigen::Vector3d::Zero();
};

}  // namespace trident::camera
