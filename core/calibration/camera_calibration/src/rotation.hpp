#pragma once
// Helpers shared by the board and the wand calibration: the median of residuals and rotations as
// angle-axis vectors (the parameters the bundle adjustments optimise).
#include <Eigen/Geometry>
#include <algorithm>
#include <cstddef>
#include <limits>
#include <vector>

namespace trident::camera_calibration::detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The upper median; NaN for no values.
inline double median(std::vector<double> v) {
    if (v.empty()) return kNaN;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
}

inline Eigen::Vector3d toAngleAxis(const Eigen::Matrix3d& R) {
    const Eigen::AngleAxisd aa(R);
    return aa.angle() * aa.axis();
}

inline Eigen::Matrix3d fromAngleAxis(const double* aa) {
    const Eigen::Vector3d v(aa[0], aa[1], aa[2]);
    const double angle = v.norm();
    return angle < 1e-15 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(angle, v / angle).toRotationMatrix();
}

}  // namespace trident::camera_calibration::detail
