#include "trident/instrument_calibration/pivot_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>

namespace trident::instrument_calibration {
namespace {

constexpr double kRad = std::numbers::pi / 180.0;

Eigen::Vector3d randomUnit(std::mt19937_64& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    for (;;) {
        const Eigen::Vector3d v(n(rng), n(rng), n(rng));
        if (v.norm() > 1e-9) return v.normalized();
    }
}

// Smallest rotation taking unit a onto unit b.
Eigen::Matrix3d alignRotation(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
}

}  // namespace

SimulatedPivot simulatePivot(const PivotSimulation& s) {
    SimulatedPivot out;
    std::mt19937_64 rng(s.seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::normal_distribution<double> n01(0.0, 1.0);

    // Tool frame: the shaft runs from the tip to the origin, direction -tip.
    const Eigen::Vector3d shaft_tool = (-s.tip_mm).normalized();
    const Eigen::Vector3d up = s.up.normalized();
    // Base orientation: the shaft along `up`, with a fixed arbitrary roll so that the tool axes are
    // not aligned with the world axes.
    const Eigen::Matrix3d base =
        alignRotation(shaft_tool, up) * Eigen::AngleAxisd(0.7, shaft_tool).toRotationMatrix();

    // Which poses are outliers: exactly round(fraction * n), at random positions.
    const std::size_t n = s.poses;
    const auto outliers = static_cast<std::size_t>(std::llround(std::clamp(s.outlier_fraction, 0.0, 1.0) *
                                                                static_cast<double>(n)));
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::shuffle(order.begin(), order.end(), rng);
    out.outlier.assign(n, false);
    for (std::size_t k = 0; k < outliers; ++k) out.outlier[order[k]] = true;

    const double cos_max = std::cos(s.spread_deg * kRad);
    for (std::size_t i = 0; i < n; ++i) {
        // Shaft direction uniform over the cap of half-angle spread_deg about `up`.
        const double c = 1.0 - u01(rng) * (1.0 - cos_max);
        const double tilt = std::acos(std::clamp(c, -1.0, 1.0));
        const double azimuth = 2.0 * std::numbers::pi * u01(rng);
        const Eigen::Vector3d e1 = up.unitOrthogonal();
        const Eigen::Vector3d e2 = up.cross(e1);
        const Eigen::Vector3d tilt_axis = std::cos(azimuth) * e1 + std::sin(azimuth) * e2;
        const double spin = (2.0 * u01(rng) - 1.0) * s.spin_deg * kRad;
        Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
        truth.linear() = Eigen::AngleAxisd(tilt, tilt_axis).toRotationMatrix() * base *
                         Eigen::AngleAxisd(spin, shaft_tool).toRotationMatrix();
        truth.translation() = s.pivot_mm - truth.linear() * s.tip_mm;  // truth * tip = pivot

        // Measurement: rotation noise about a random axis, per-axis translation noise.
        Eigen::Isometry3d measured = truth;
        const Eigen::Vector3d axis = randomUnit(rng);
        const double angle = s.noise_rotation_deg * kRad * n01(rng);
        measured.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix() * truth.linear();
        measured.translation() += s.noise_position_mm * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
        // Draw the outlier error for every pose so the noise of the others does not depend on
        // which poses are outliers.
        const Eigen::Vector3d out_dir = randomUnit(rng);
        const double out_len = s.outlier_min_mm + u01(rng) * (s.outlier_max_mm - s.outlier_min_mm);
        const Eigen::Vector3d out_axis = randomUnit(rng);
        const double out_angle = u01(rng) * s.outlier_rotation_deg * kRad;
        if (out.outlier[i]) {
            measured.linear() = Eigen::AngleAxisd(out_angle, out_axis).toRotationMatrix() * measured.linear();
            measured.translation() += out_len * out_dir;
        }
        std::vector<Eigen::Vector3d> markers;
        markers.reserve(s.markers.size());
        for (const auto& m : s.markers) {
            markers.push_back(measured * m + s.marker_noise_mm * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)));
        }
        out.truth.push_back(truth);
        out.poses.push_back(measured);
        out.marker_frames.push_back(std::move(markers));
    }
    return out;
}

}  // namespace trident::instrument_calibration
