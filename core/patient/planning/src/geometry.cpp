#include "trident/planning/geometry.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace trident::planning {

double signedDistance(const Cylinder& c, const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = c.bottom - c.top;
    const double length = d.norm();
    const Eigen::Vector3d u = length > 0 ? Eigen::Vector3d(d / length) : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d q = p - c.top;
    const double t = q.dot(u);
    const double rho = (q - t * u).norm();
    const double axial = std::max(-t, t - length);  // > 0 beyond a face
    const double radial = rho - c.radius;           // > 0 outside the wall
    if (axial <= 0 && radial <= 0) return std::max(axial, radial);
    const double a = std::max(axial, 0.0), r = std::max(radial, 0.0);
    return std::sqrt(a * a + r * r);
}

double segmentDistance(const Cylinder& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       Eigen::Vector3d* closest) {
    const auto at = [&](double s) { return signedDistance(c, a + s * (b - a)); };
    // Golden-section search on [0, 1]: the signed distance to a convex set is convex along a line.
    constexpr double kInvPhi = 0.6180339887498949;
    double lo = 0.0, hi = 1.0;
    double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
    double f1 = at(x1), f2 = at(x2);
    const double scale = std::max((b - a).norm(), 1e-12);
    while ((hi - lo) * scale > 1e-9) {
        if (f1 <= f2) {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - kInvPhi * (hi - lo);
            f1 = at(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + kInvPhi * (hi - lo);
            f2 = at(x2);
        }
    }
    double best_s = 0.5 * (lo + hi), best = at(best_s);
    for (const double s : {0.0, 1.0}) {
        const double f = at(s);
        if (f < best) {
            best = f;
            best_s = s;
        }
    }
    if (closest) *closest = a + best_s * (b - a);
    return best;
}

double tubeDistance(const Cylinder& c, const std::vector<Eigen::Vector3d>& polyline, double tube_radius,
                    Eigen::Vector3d* closest) {
    if (polyline.empty()) return std::numeric_limits<double>::infinity();
    double best = std::numeric_limits<double>::infinity();
    if (polyline.size() == 1) {
        if (closest) *closest = polyline.front();
        return signedDistance(c, polyline.front()) - tube_radius;
    }
    for (std::size_t i = 0; i + 1 < polyline.size(); ++i) {
        Eigen::Vector3d p;
        const double d = segmentDistance(c, polyline[i], polyline[i + 1], &p);
        if (d < best) {
            best = d;
            if (closest) *closest = p;
        }
    }
    return best - tube_radius;
}

void perpendicularBasis(const Eigen::Vector3d& axis, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
    const Eigen::Vector3d helper =
        std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    e1 = axis.cross(helper).normalized();
    e2 = axis.cross(e1).normalized();
}

}  // namespace trident::planning
