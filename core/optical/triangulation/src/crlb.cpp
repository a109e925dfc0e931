#include "trident/triangulation/crlb.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace trident::triangulation {

Eigen::Matrix3d informationMatrix(const std::vector<camera::CameraModel>& cameras, const Eigen::Vector3d& X) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    for (const auto& cam : cameras) {
        camera::CameraModel::Jacobian J;
        cam.project(X, J);
        H += J.transpose() * J;
    }
    return H;
}

PrecisionBound cramerRaoBound(const std::vector<camera::CameraModel>& cameras, const Eigen::Vector3d& X,
                              double sigma_px) {
    PrecisionBound b;
    for (const auto& cam : cameras)
        if (!cam.isInFront(X)) return b;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(informationMatrix(cameras, X));
    const Eigen::Vector3d ev = eig.eigenvalues();
    if (!(ev(0) > 1e-12 * ev(2))) return b;
    b.covariance = sigma_px * sigma_px *
                   (eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose());
    b.rms_mm = std::sqrt(b.covariance.trace());
    b.valid = true;
    return b;
}

}  // namespace trident::triangulation
