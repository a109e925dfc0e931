#pragma once
// Weighted rigid fit of model (tool-frame) points to measured (tracker-frame) points:
// Kabsch / Umeyama without scale, always a proper rotation (det R = +1), with the fiducial
// (marker) registration error and a first-order covariance of the fitted pose.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace trident::tool_identification {

enum class Weighting {
    UNIT,           // every point counts the same
    INVERSE_TRACE,  // w_i = 1 / trace(covariance_i); unit weights when no covariances are given
};

struct RigidFit {
    bool valid = false;
    std::string message;  // why, when not valid
    // Maps model points onto measured points: measured_i ~ transform * model_i (mm).
    Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
    // FRE: RMS distance of the fitted model points to the measured points, unweighted (mm).
    double fre_mm = 0.0;
    std::vector<Eigen::Vector3d> residuals;  // measured_i - transform * model_i, input order
    std::vector<double> residuals_mm;        // |residuals_i|
    std::vector<double> weights;             // the weights used, normalised to sum 1
    // First-order covariance of the pose, present when point covariances were given. The pose
    // error is parameterised as a small rotation vector omega (rad, tracker axes) about the point
    // `covariance_center` (the weighted centroid of the measured points) and a translation tau
    // (mm) of that point: a fitted point x moves by omega x (x - c) + tau.
    // Order: (omega, tau). Gauss-Newton propagation of the point covariances through the fit.
    bool has_covariance = false;
    Eigen::Matrix<double, 6, 6> pose_covariance = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Vector3d covariance_center = Eigen::Vector3d::Zero();
};

// At least 3 pairs, not all collinear (in either set). `covariances` is empty or one 3x3 (mm^2)
// per measured point. Non-finite input or degenerate geometry gives valid == false.
RigidFit fitRigid(const std::vector<Eigen::Vector3d>& model, const std::vector<Eigen::Vector3d>& measured,
                  const std::vector<Eigen::Matrix3d>& covariances = {}, Weighting weighting = Weighting::INVERSE_TRACE);

// Predicted covariance (mm^2, tracker frame) of transform * tool_point from the fit's pose
// covariance (zero when the fit has none).
Eigen::Matrix3d predictedPointCovariance(const RigidFit& fit, const Eigen::Vector3d& tool_point);

// Predicted covariance of the direction transform.linear() * tool_direction (normalised), in the
// tracker frame (rad^2 for small angles; rank 2, nothing along the direction).
Eigen::Matrix3d predictedDirectionCovariance(const RigidFit& fit, const Eigen::Vector3d& tool_direction);

// The FRE expected from noise alone, sqrt(E[FRE^2]) ~ sqrt((3n - 6) / (3n) * mean trace(cov_i)),
// exact for equal isotropic covariances and unit weights; 0 for fewer than 3 points.
double expectedFre(const std::vector<Eigen::Matrix3d>& covariances);

// An upper quantile of the FRE from noise alone: n FRE^2 / mean-variance is taken as chi-square
// with 3n - 6 degrees of freedom (Wilson-Hilferty), z the one-sided standard normal quantile
// (2.326: 99 %). 0 for fewer than 3 points.
double noiseFreQuantile(const std::vector<Eigen::Matrix3d>& covariances, double z = 2.326);

}  // namespace trident::tool_identification
