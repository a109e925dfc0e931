#pragma once
// Cramer-Rao lower bound on the 3D error of a triangulated point: with independent Gaussian
// centroid noise sigma (px, per coordinate) in each view, any unbiased estimator has covariance
// >= sigma^2 (J^T J)^-1, J the stacked 2x3 Jacobians d pixel / d X of the views at the true point.
#include <Eigen/Core>
#include <vector>

#include "trident/camera/camera_model.hpp"

namespace trident::triangulation {

struct PrecisionBound {
    bool valid = false;  // false if a camera does not see the point in front or J^T J is singular
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // mm^2
    double rms_mm = 0.0;                                   // sqrt(trace(covariance))
};

// Fisher information J^T J (px^2 / mm^2, without the 1/sigma^2) of the given views at X.
Eigen::Matrix3d informationMatrix(const std::vector<camera::CameraModel>& cameras, const Eigen::Vector3d& X);

// The bound for all the given cameras observing the true point X.
PrecisionBound cramerRaoBound(const std::vector<camera::CameraModel>& cameras, const Eigen::Vector3d& X,
                              double sigma_px);

}  // namespace trident::triangulation
