#include "trident/deviation/deviation.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <numbers>
#include <cmath>
#include <limits>
#include <string>

#include "trident/sdk/errors.hpp"

namespace trident::deviation {
namespace {

constexpr double kMinLengthMm = 1e-6;

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// Angle between two directions in degrees; atan2 of |a x b| and a.b is accurate near 0 and 180.
double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / std::numbers::pi;
}

}  // namespace

Deviation computeDeviation(const Eigen::Vector3d& planned_entry, const Eigen::Vector3d& planned_apex,
                           const Eigen::Vector3d& actual_entry, const Eigen::Vector3d& actual_apex) {
    if (!finite(planned_entry) || !finite(planned_apex) || !finite(actual_entry) || !finite(actual_apex))
        throw ConfigError("", "deviation: a planned or actual point is not finite");
    const Eigen::Vector3d planned = planned_apex - planned_entry;
    const Eigen::Vector3d actual = actual_apex - actual_entry;
    if (planned.norm() < kMinLengthMm)
        throw ConfigError("", "deviation: the planned entry and apex coincide; the planned axis is undefined");
    if (actual.norm() < kMinLengthMm)
        throw ConfigError("", "deviation: the actual entry and apex coincide; the actual axis is undefined");
    const Eigen::Vector3d u = planned.normalized();
    const Eigen::Vector3d d_entry = actual_entry - planned_entry;
    const Eigen::Vector3d d_apex = actual_apex - planned_apex;
    Deviation d;
    d.entry_mm = d_entry.norm();  // En (Fig. 9c)
    d.exit_mm = d_apex.norm();    // Ex
    d.angle_deg = angleDeg(planned, actual);  // An
    d.depth_mm = d_apex.dot(u);
    d.lateral_entry_mm = (d_entry - d_entry.dot(u) * u).norm();
    d.lateral_exit_mm = (d_apex - d_apex.dot(u) * u).norm();
    return d;
}

LineFit fitLine(const std::vector<Eigen::Vector3d>& points) {
    if (points.size() < 2)
        throw ConfigError("", "line fit: needs at least 2 points, got " + std::to_string(points.size()));
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (!finite(points[i])) throw ConfigError("", "line fit: point " + std::to_string(i) + " is not finite");
    }
    const double n = static_cast<double>(points.size());
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : points) c += p;
    c /= n;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto& p : points) scatter += (p - c) * (p - c).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter / n);
    if (eig.info() != Eigen::Success) throw ConfigError("", "line fit: the eigen decomposition failed");
    // Eigenvalues ascending: the last is the variance along the line.
    const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);
    const double along = std::sqrt(lambda(2)), across = std::sqrt(lambda(1));
    if (along < kMinLengthMm) throw ConfigError("", "line fit: the points coincide (spread below 1e-6 mm)");
    if (across >= kMaxCrossToAlongSpread * along) {
        throw ConfigError("", "line fit: the points have no dominant direction (spread " + std::to_string(across) +
                                  " mm across vs " + std::to_string(along) + " mm along the best line)");
    }
    LineFit fit;
    fit.centroid = c;
    fit.direction = eig.eigenvectors().col(2).normalized();
    if ((points.back() - points.front()).dot(fit.direction) < 0) fit.direction = -fit.direction;
    double ss = 0.0;
    for (const auto& p : points) {
        const Eigen::Vector3d r = p - c;
        ss += (r - r.dot(fit.direction) * fit.direction).squaredNorm();
    }
    fit.rms_mm = std::sqrt(ss / n);
    fit.points = static_cast<int>(points.size());
    return fit;
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> boreholeEndpoints(const std::vector<Eigen::Vector3d>& points,
                                                              const Eigen::Vector3d& planned_entry,
                                                              const Eigen::Vector3d& planned_apex) {
    const Eigen::Vector3d planned = planned_apex - planned_entry;
    if (!finite(planned) || planned.norm() < kMinLengthMm)
        throw ConfigError("", "borehole: the planned axis is undefined (entry and apex coincide or are not finite)");
    const LineFit fit = fitLine(points);
    Eigen::Vector3d d = fit.direction;
    if (d.dot(planned) < 0) d = -d;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& p : points) {
        const double t = (p - fit.centroid).dot(d);
        lo = std::min(lo, t);
        hi = std::max(hi, t);
    }
    return {fit.centroid + lo * d, fit.centroid + hi * d};
}

Stats stats(const std::vector<double>& values) {
    Stats s;
    s.n = static_cast<int>(values.size());
    if (values.empty()) return s;
    double sum = 0.0;
    for (double v : values) {
        sum += v;
        if (std::abs(v) > std::abs(s.max)) s.max = v;
    }
    s.mean = sum / s.n;
    double ss = 0.0;
    for (double v : values) ss += (v - s.mean) * (v - s.mean);
    s.std = s.n > 1 ? std::sqrt(ss / (s.n - 1)) : 0.0;
    s.population_std = std::sqrt(ss / s.n);
    return s;
}

SeriesSummary summarize(const std::vector<Deviation>& deviations) {
    std::vector<double> en, ex, an, de, le, lx;
    for (const auto& d : deviations) {
        en.push_back(d.entry_mm);
        ex.push_back(d.exit_mm);
        an.push_back(d.angle_deg);
        de.push_back(d.depth_mm);
        le.push_back(d.lateral_entry_mm);
        lx.push_back(d.lateral_exit_mm);
    }
    return {stats(en), stats(ex), stats(an), stats(de), stats(le), stats(lx)};
}

std::vector<ReferenceRow> referenceRows() {
    const double na = std::numeric_limits<double>::quiet_NaN();
    return {
        {"Bi et al. 2022, TSV phantom (paper Table 1, n = 10)", 0.553, 0.203, 0.878, 0.315, 2.23, 0.989,
         "Std as printed: population std (divides by n)"},
        {"Stefanelli et al. [26] (paper Table 2)", 0.71, na, 1.00, na, 2.26, na, "means only"},
        {"Block et al. [24] (paper Table 2)", 1.37, na, 1.56, na, 3.62, na, "means only"},
        {"Tahmaseb et al. [25] (paper Table 2)", 1.45, na, 2.99, na, 4.00, na, "means only"},
        {"Manual operation [11] (paper Table 2)", 1.67, na, 2.51, na, 7.69, na, "means only"},
        {"Dynamic navigation in vitro, peers (BRIEF section 7)", na, na, na, na, na, na,
         "ranges: entry 0.5-0.9 mm, exit 0.9-1.1 mm, angle 1.8-2.3 deg"},
    };
}

}  // namespace trident::deviation
