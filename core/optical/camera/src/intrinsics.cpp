#include "trident/camera/intrinsics.hpp"

#include <Eigen/LU>
#include <cmath>

namespace trident::camera {

Eigen::Vector2d distortNormalized(const Distortion& d, const Eigen::Vector2d& xu, Eigen::Matrix2d* jacobian) {
    const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
    const double x = xu.x(), y = xu.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const Eigen::Vector2d xd(x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
                             y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
    if (jacobian) {
        const double dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);  // d radial / d r2
        (*jacobian)(0, 0) = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x;
        (*jacobian)(0, 1) = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
        (*jacobian)(1, 0) = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
        (*jacobian)(1, 1) = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x;
    }
    return xd;
}

Eigen::Vector2d undistortNormalized(const Distortion& d, const Eigen::Vector2d& xd, bool* converged) {
    constexpr double kTolerance = 1e-14;
    Eigen::Vector2d x = xd;  // the distortion is mild: start at the distorted point
    Eigen::Vector2d best = x;
    double best_err = INFINITY;
    for (int it = 0; it < 50; ++it) {
        Eigen::Matrix2d J;
        const Eigen::Vector2d f = distortNormalized(d, x, &J) - xd;
        const double err = f.norm();
        if (!std::isfinite(err)) break;
        if (err < best_err) {
            best_err = err;
            best = x;
        }
        if (err < kTolerance) break;
        const double det = J.determinant();
        // Newton step; a plain fixed-point step where the Jacobian is singular.
        x -= std::abs(det) > 1e-12 ? Eigen::Vector2d(J.inverse() * f) : f;
    }
    if (converged) *converged = best_err < kTolerance * 100.0;
    return best;
}

Eigen::Vector2d pixelToNormalized(const Eigen::Matrix3d& K, const Eigen::Vector2d& px) {
    const double y = (px.y() - K(1, 2)) / K(1, 1);
    return {(px.x() - K(0, 2) - K(0, 1) * y) / K(0, 0), y};
}

Eigen::Vector2d normalizedToPixel(const Eigen::Matrix3d& K, const Eigen::Vector2d& xn) {
    return {K(0, 0) * xn.x() + K(0, 1) * xn.y() + K(0, 2), K(1, 1) * xn.y() + K(1, 2)};
}

}  // namespace trident::camera
