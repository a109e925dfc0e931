#pragma once
// Epipolar geometry from the calibration (paper section 2.1.2, eqs. 7-8). All pixels here are IDEAL
// (undistorted) pixels: use CameraModel::undistortPixel on detected centroids first.
// Lines are homogeneous (a, b, c) with a u + b v + c = 0.
#include <Eigen/Core>
#include <optional>

#include "trident/camera/camera_model.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::camera {

// F such that x_b^T F x_a = 0, i.e. l_b = F x_a is the epipolar line in b of x_a in a
// (F = K_b^-T [t_ab]x R_ab K_a^-1, scaled to unit Frobenius norm). Throws trident::Error when the
// two optical centres coincide (no epipolar geometry).
Eigen::Matrix3d fundamental(const CameraModel& a, const CameraModel& b);

// l_b = F (u, v, 1).
Eigen::Vector3d epipolarLine(const Eigen::Matrix3d& F, const Eigen::Vector2d& ideal_px_a);
// Distance in pixels from a point to a line.
double pointLineDistance(const Eigen::Vector3d& line, const Eigen::Vector2d& px);
// Angle between two lines in [0, pi/2] rad.
double lineAngle(const Eigen::Vector3d& l1, const Eigen::Vector3d& l2);
// Intersection of two lines; none if they are (nearly) parallel, angle below min_angle_rad.
std::optional<Eigen::Vector2d> intersectLines(const Eigen::Vector3d& l1, const Eigen::Vector3d& l2,
                                              double min_angle_rad = 1e-6);

}  // namespace trident::camera
