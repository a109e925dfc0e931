#include "trident/tool_identification/rigid_fit.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace trident::tool_identification {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
    Eigen::Matrix3d s;
    s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
    return s;
}

// Jacobian of a fitted point x with respect to (omega, tau) about centre c: -[x - c]x, I.
Eigen::Matrix<double, 3, 6> pointJacobian(const Eigen::Vector3d& x, const Eigen::Vector3d& c) {
    Eigen::Matrix<double, 3, 6> a;
    a.leftCols<3>() = -skew(x - c);
    a.rightCols<3>().setIdentity();
    return a;
}

// Largest distance of a point from the principal line of the set, relative to the set's extent.
bool collinear(const std::vector<Eigen::Vector3d>& pts, const std::vector<double>& w, const Eigen::Vector3d& c) {
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < pts.size(); ++i) scatter += w[i] * (pts[i] - c) * (pts[i] - c).transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(scatter);
    const Eigen::Vector3d s = svd.singularValues();
    return !(s(0) > 0.0) || s(1) <= 1e-12 * s(0);
}

bool finite(const Eigen::Vector3d& v) {
    return v.allFinite();
}

}  // namespace

RigidFit fitRigid(const std::vector<Eigen::Vector3d>& model, const std::vector<Eigen::Vector3d>& measured,
                  const std::vector<Eigen::Matrix3d>& covariances, Weighting weighting) {
    RigidFit fit;
    const std::size_t n = model.size();
    if (n != measured.size()) {
        fit.message = "model and measured point counts differ";
        return fit;
    }
    if (!covariances.empty() && covariances.size() != n) {
        fit.message = "covariance count differs from point count";
        return fit;
    }
    if (n < 3) {
        fit.message = "a rigid fit needs at least 3 points";
        return fit;
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (!finite(model[i]) || !finite(measured[i]) || (!covariances.empty() && !covariances[i].allFinite())) {
            fit.message = "non-finite input";
            return fit;
        }
    }

    // Weights, normalised to sum 1.
    fit.weights.assign(n, 1.0);
    if (weighting == Weighting::INVERSE_TRACE && !covariances.empty()) {
        for (std::size_t i = 0; i < n; ++i) {
            const double tr = covariances[i].trace();
            if (!(tr > 0.0)) {
                fit.message = "covariance with non-positive trace";
                return fit;
            }
            fit.weights[i] = 1.0 / tr;
        }
    }
    double wsum = 0.0;
    for (double w : fit.weights) wsum += w;
    for (double& w : fit.weights) w /= wsum;

    Eigen::Vector3d cm = Eigen::Vector3d::Zero();
    Eigen::Vector3d cp = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        cm += fit.weights[i] * model[i];
        cp += fit.weights[i] * measured[i];
    }
    if (collinear(model, fit.weights, cm)) {
        fit.message = "model points are collinear: rotation about their line is undetermined";
        return fit;
    }
    if (collinear(measured, fit.weights, cp)) {
        fit.message = "measured points are collinear: rotation about their line is undetermined";
        return fit;
    }

    // H = sum w (m - cm)(p - cp)^T = U S V^T; R = V diag(1, 1, sign det(V U^T)) U^T.
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < n; ++i) h += fit.weights[i] * (model[i] - cm) * (measured[i] - cp).transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix3d u = svd.matrixU();
    const Eigen::Matrix3d v = svd.matrixV();
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    if ((v * u.transpose()).determinant() < 0.0) d(2, 2) = -1.0;
    const Eigen::Matrix3d r = v * d * u.transpose();
    fit.transform = Eigen::Isometry3d::Identity();
    fit.transform.linear() = r;
    fit.transform.translation() = cp - r * cm;

    double sum2 = 0.0;
    fit.residuals.resize(n);
    fit.residuals_mm.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        fit.residuals[i] = measured[i] - fit.transform * model[i];
        fit.residuals_mm[i] = fit.residuals[i].norm();
        sum2 += fit.residuals[i].squaredNorm();
    }
    fit.fre_mm = std::sqrt(sum2 / static_cast<double>(n));
    fit.valid = true;

    // Pose covariance: the fit minimises sum w_i |x_i(theta) - p_i|^2, so to first order
    // delta = N^-1 sum w_i A_i^T eps_i with N = sum w_i A_i^T A_i, and
    // Cov = N^-1 (sum w_i^2 A_i^T Sigma_i A_i) N^-1.
    if (!covariances.empty()) {
        fit.covariance_center = cp;
        Eigen::Matrix<double, 6, 6> nmat = Eigen::Matrix<double, 6, 6>::Zero();
        Eigen::Matrix<double, 6, 6> mmat = Eigen::Matrix<double, 6, 6>::Zero();
        for (std::size_t i = 0; i < n; ++i) {
            const Eigen::Matrix<double, 3, 6> a = pointJacobian(fit.transform * model[i], cp);
            nmat += fit.weights[i] * a.transpose() * a;
            mmat += fit.weights[i] * fit.weights[i] * a.transpose() * covariances[i] * a;
        }
        Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(nmat);
        if (lu.rank() == 6) {
            const Eigen::Matrix<double, 6, 6> ninv = lu.inverse();
            fit.pose_covariance = ninv * mmat * ninv;
            fit.pose_covariance = 0.5 * (fit.pose_covariance + fit.pose_covariance.transpose()).eval();
            fit.has_covariance = true;
        }
    }
    return fit;
}

Eigen::Matrix3d predictedPointCovariance(const RigidFit& fit, const Eigen::Vector3d& tool_point) {
    if (!fit.valid || !fit.has_covariance) return Eigen::Matrix3d::Zero();
    const Eigen::Matrix<double, 3, 6> a = pointJacobian(fit.transform * tool_point, fit.covariance_center);
    return a * fit.pose_covariance * a.transpose();
}

Eigen::Matrix3d predictedDirectionCovariance(const RigidFit& fit, const Eigen::Vector3d& tool_direction) {
    if (!fit.valid || !fit.has_covariance || !(tool_direction.norm() > 0.0)) return Eigen::Matrix3d::Zero();
    // d(R a) = omega x (R a) = -[R a]x omega.
    const Eigen::Vector3d ra = fit.transform.linear() * tool_direction.normalized();
    const Eigen::Matrix3d j = -skew(ra);
    return j * fit.pose_covariance.topLeftCorner<3, 3>() * j.transpose();
}

double expectedFre(const std::vector<Eigen::Matrix3d>& covariances) {
    const std::size_t n = covariances.size();
    if (n < 3) return 0.0;
    double tr = 0.0;
    for (const auto& c : covariances) tr += c.trace();
    const double dn = static_cast<double>(n);
    const double fre2 = (3.0 * dn - 6.0) / (3.0 * dn) * tr / dn;
    return fre2 > 0.0 ? std::sqrt(fre2) : 0.0;
}

double noiseFreQuantile(const std::vector<Eigen::Matrix3d>& covariances, double z) {
    const std::size_t n = covariances.size();
    if (n < 3) return 0.0;
    const double dof = 3.0 * static_cast<double>(n) - 6.0;
    const double e = expectedFre(covariances);
    if (!(dof > 0.0) || !(e > 0.0)) return 0.0;
    const double a = 2.0 / (9.0 * dof);
    const double c = std::max(0.0, 1.0 - a + z * std::sqrt(a));
    const double quantile = dof * c * c * c;  // chi-square quantile, Wilson-Hilferty
    return e * std::sqrt(quantile / dof);
}

}  // namespace trident::tool_identification
