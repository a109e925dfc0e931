#include "trident/camera/epipolar.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "trident/sdk/errors.hpp"

namespace trident::camera {

Eigen::Matrix3d fundamental(const CameraModel& a, const CameraModel& b) {
    // Pose of b relative to a: x_b = R_ab x_a + t_ab.
    const Eigen::Matrix3d R_ab = b.R() * a.R().transpose();
    const Eigen::Vector3d t_ab = b.t() - R_ab * a.t();
    if (t_ab.norm() < 1e-9) {
        throw Error("cameras '" + a.name() + "' and '" + b.name() + "' share their optical centre: no epipolar geometry");
    }
    Eigen::Matrix3d tx;
    tx << 0, -t_ab.z(), t_ab.y(), t_ab.z(), 0, -t_ab.x(), -t_ab.y(), t_ab.x(), 0;
    const Eigen::Matrix3d E = tx * R_ab;  // essential matrix
    const Eigen::Matrix3d F = b.K().inverse().transpose() * E * a.K().inverse();
    return F / F.norm();
}

Eigen::Vector3d epipolarLine(const Eigen::Matrix3d& F, const Eigen::Vector2d& x) { return F * x.homogeneous(); }

double pointLineDistance(const Eigen::Vector3d& l, const Eigen::Vector2d& px) {
    return std::abs(l.dot(px.homogeneous())) / l.head<2>().norm();
}

double lineAngle(const Eigen::Vector3d& l1, const Eigen::Vector3d& l2) {
    const Eigen::Vector2d n1 = l1.head<2>().normalized(), n2 = l2.head<2>().normalized();
    return std::atan2(std::abs(n1.x() * n2.y() - n1.y() * n2.x()), std::abs(n1.dot(n2)));
}

std::optional<Eigen::Vector2d> intersectLines(const Eigen::Vector3d& l1, const Eigen::Vector3d& l2,
                                              double min_angle_rad) {
    if (!(lineAngle(l1, l2) >= min_angle_rad)) return std::nullopt;
    const Eigen::Vector3d p = l1.cross(l2);
    return p.head<2>() / p.z();
}

}  // namespace trident::camera
