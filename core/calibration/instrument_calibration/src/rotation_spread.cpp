#include "trident/instrument_calibration/rotation_spread.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace trident::instrument_calibration {

RotationSpread measureRotationSpread(const std::vector<Eigen::Matrix3d>& rotations) {
    RotationSpread out;
    if (rotations.empty()) return out;
    Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
    for (const auto& r : rotations) sum += r;
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
    out.mean_rotation = svd.matrixU() * d * svd.matrixV().transpose();

    constexpr double deg = 180.0 / std::numbers::pi;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto& r : rotations) {
        const Eigen::Matrix3d rel = out.mean_rotation.transpose() * r;
        // The angle from the trace (robust for slightly non-orthonormal input), the axis from the
        // quaternion of the projected rotation.
        const double c = std::clamp((rel.trace() - 1.0) / 2.0, -1.0, 1.0);
        const double angle = std::acos(c);
        out.max_deg = std::max(out.max_deg, angle * deg);
        const Eigen::AngleAxisd aa(Eigen::Quaterniond(rel).normalized());
        const Eigen::Vector3d omega = aa.axis() * aa.angle();
        scatter += omega * omega.transpose();
    }
    scatter /= static_cast<double>(rotations.size());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    // Eigen sorts ascending; report descending.
    for (int k = 0; k < 3; ++k) {
        out.principal_deg(k) = std::sqrt(std::max(0.0, eig.eigenvalues()(2 - k))) * deg;
        out.principal_axes.col(k) = eig.eigenvectors().col(2 - k);
    }
    return out;
}

}  // namespace trident::instrument_calibration
