#include "trident/navigation/guidance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace trident::navigation {

GuidanceValues computeGuidance(const Eigen::Vector3d& tip_mm, const Eigen::Vector3d& axis, const PlannedAxis& plan) {
    GuidanceValues g;
    g.tip_mm = tip_mm;
    g.axis = axis.normalized();
    const Eigen::Vector3d d = plan.direction();
    const Eigen::Vector3d from_entry = tip_mm - plan.entry_mm;
    g.entry_distance_mm = from_entry.norm();
    g.depth_mm = from_entry.dot(d);
    g.lateral_mm = (from_entry - g.depth_mm * d).norm();
    g.depth_to_apex_mm = plan.length() - g.depth_mm;
    g.angle_deg = std::atan2(g.axis.cross(d).norm(), g.axis.dot(d)) * 180.0 / std::numbers::pi;
    return g;
}

namespace {

// Closest distance between segments [p0, p1] and [q0, q1] (clamped parameters).
double segmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                       const Eigen::Vector3d& q1) {
    const Eigen::Vector3d u = p1 - p0, v = q1 - q0, w = p0 - q0;
    const double a = u.dot(u), b = u.dot(v), c = v.dot(v), d = u.dot(w), e = v.dot(w);
    const double den = a * c - b * b;
    double s = 0.0, t = 0.0;
    if (a <= 1e-18 && c <= 1e-18) return w.norm();
    if (a <= 1e-18) {
        t = std::clamp(e / c, 0.0, 1.0);
    } else if (c <= 1e-18) {
        s = std::clamp(-d / a, 0.0, 1.0);
    } else {
        s = den > 1e-12 * a * c ? std::clamp((b * e - c * d) / den, 0.0, 1.0) : 0.0;
        t = (b * s + e) / c;
        if (t < 0.0) {
            t = 0.0;
            s = std::clamp(-d / a, 0.0, 1.0);
        } else if (t > 1.0) {
            t = 1.0;
            s = std::clamp((b - d) / a, 0.0, 1.0);
        }
    }
    return (p0 + s * u - (q0 + t * v)).norm();
}

}  // namespace

double segmentToPolylineDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const std::vector<Eigen::Vector3d>& polyline) {
    double best = std::numeric_limits<double>::infinity();
    if (polyline.size() == 1) return segmentDistance(a, b, polyline[0], polyline[0]);
    for (std::size_t i = 1; i < polyline.size(); ++i) {
        best = std::min(best, segmentDistance(a, b, polyline[i - 1], polyline[i]));
    }
    return best;
}

double distanceToPolyline(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& polyline) {
    return segmentToPolylineDistance(p, p, polyline);
}

}  // namespace trident::navigation
