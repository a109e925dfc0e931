#include "trident/camera/camera_model.hpp"

#include <utility>

namespace trident::camera {

CameraModel::CameraModel(std::string name, Intrinsics intrinsics, const Eigen::Matrix3d& R, const Eigen::Vector3d& t)
    : name_(std::move(name)), intrinsics_(std::move(intrinsics)), R_(R), t_(t) {}

Eigen::Matrix<double, 3, 4> CameraModel::projectionMatrix() const {
    Eigen::Matrix<double, 3, 4> Rt;
    Rt << R_, t_;
    return intrinsics_.K * Rt;
}

Eigen::Vector2d CameraModel::project(const Eigen::Vector3d& X) const {
    const Eigen::Vector3d xc = toCamera(X);
    const Eigen::Vector2d xu = xc.head<2>() * (1.0 / xc.z());  // as in the Jacobian variant
    return normalizedToPixel(intrinsics_.K, distortNormalized(intrinsics_.dist, xu));
}

Eigen::Vector2d CameraModel::project(const Eigen::Vector3d& X, Jacobian& J) const {
    const Eigen::Vector3d xc = toCamera(X);
    const double iz = 1.0 / xc.z();
    const Eigen::Vector2d xu = xc.head<2>() * iz;
    Eigen::Matrix2d Jd;
    const Eigen::Vector2d xd = distortNormalized(intrinsics_.dist, xu, &Jd);
    // Chain rule: pixel <- (x'', y'') <- (x', y') <- x_cam <- X_world.
    Eigen::Matrix<double, 2, 3> Jn;
    Jn << iz, 0.0, -xu.x() * iz, 0.0, iz, -xu.y() * iz;
    const Eigen::Matrix2d Kp = intrinsics_.K.topLeftCorner<2, 2>();
    J = Kp * Jd * Jn * R_;
    return normalizedToPixel(intrinsics_.K, xd);
}

Eigen::Vector2d CameraModel::projectIdeal(const Eigen::Vector3d& X) const {
    const Eigen::Vector3d xc = toCamera(X);
    return normalizedToPixel(intrinsics_.K, xc.head<2>() / xc.z());
}

Eigen::Vector2d CameraModel::undistortPixel(const Eigen::Vector2d& px) const {
    const Eigen::Vector2d xd = pixelToNormalized(intrinsics_.K, px);
    return normalizedToPixel(intrinsics_.K, undistortNormalized(intrinsics_.dist, xd));
}

Eigen::Vector2d CameraModel::distortPixel(const Eigen::Vector2d& ideal_px) const {
    const Eigen::Vector2d xu = pixelToNormalized(intrinsics_.K, ideal_px);
    return normalizedToPixel(intrinsics_.K, distortNormalized(intrinsics_.dist, xu));
}

Eigen::Vector3d CameraModel::normalizedRay(const Eigen::Vector2d& px) const {
    const Eigen::Vector2d xu = undistortNormalized(intrinsics_.dist, pixelToNormalized(intrinsics_.K, px));
    return {xu.x(), xu.y(), 1.0};
}

Eigen::Vector3d CameraModel::worldRay(const Eigen::Vector2d& px) const {
    return (R_.transpose() * normalizedRay(px)).normalized();
}

bool CameraModel::isInFront(const Eigen::Vector3d& X, double min_depth_mm) const {
    return toCamera(X).z() > min_depth_mm;
}

bool CameraModel::isInImage(const Eigen::Vector2d& px, double margin) const {
    return px.x() >= -0.5 + margin && px.y() >= -0.5 + margin && px.x() <= intrinsics_.width - 0.5 - margin &&
           px.y() <= intrinsics_.height - 0.5 - margin;
}

}  // namespace trident::camera
