#pragma once
// Internal geometry of the jaw phantom: the parabolic dental arch and the fixed anatomy around it.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "trident/phantom/phantom.hpp"

namespace trident::phantom::detail {

// A value in Hounsfield units as a voxel: rounded, clamped to [kMinHu, kMaxHu].
inline std::int16_t hu(double value) {
    return static_cast<std::int16_t>(std::floor(std::clamp(value, kMinHu, kMaxHu) + 0.5));
}

// The arch centreline y = a x^2 in the axial plane, parametrised by t = x; s is the arc length from
// the apex (negative on the patient's right, x < 0).
struct Arch {
    double a = 0.05;  // 1/mm: first molars about 46 mm apart

    double sOfT(double t) const {
        const double q = 2.0 * a * t;
        return 0.5 * t * std::sqrt(1.0 + q * q) + std::asinh(q) / (4.0 * a);
    }
    double tOfS(double s) const {
        double t = s;
        for (int i = 0; i < 60; ++i) {
            const double step = (sOfT(t) - s) / std::sqrt(1.0 + 4.0 * a * a * t * t);
            t -= step;
            if (std::abs(step) < 1e-12) break;
        }
        return t;
    }
    Eigen::Vector2d point(double t) const { return {t, a * t * t}; }
    // Unit normal pointing out of the U (buccal / labial side).
    Eigen::Vector2d buccal(double t) const { return Eigen::Vector2d(2.0 * a * t, -1.0).normalized(); }
    // Point on the arch at arc length s, offset u mm buccally, at height z.
    Eigen::Vector3d at(double s, double u, double z) const {
        const double t = tOfS(s);
        const Eigen::Vector2d p = point(t) + u * buccal(t);
        return {p.x(), p.y(), z};
    }
    // Parameter t of the arch point nearest to (x, y): real roots of 2a^2 t^3 + (1 - 2 a y) t - x = 0.
    double closestT(double x, double y) const {
        const double p = (1.0 - 2.0 * a * y) / (2.0 * a * a);
        const double q = -x / (2.0 * a * a);
        const double disc = q * q / 4.0 + p * p * p / 27.0;
        std::array<double, 3> roots{};
        int n = 0;
        if (disc >= 0.0) {
            const double r = std::sqrt(disc);
            roots[n++] = std::cbrt(-q / 2.0 + r) + std::cbrt(-q / 2.0 - r);
        } else {
            const double m = 2.0 * std::sqrt(-p / 3.0);
            const double arg = std::clamp(3.0 * q / (p * m), -1.0, 1.0);
            const double theta = std::acos(arg) / 3.0;
            for (int k = 0; k < 3; ++k) roots[n++] = m * std::cos(theta - 2.0 * std::numbers::pi * k / 3.0);
        }
        double best = roots[0], best_d = 1e300;
        for (int k = 0; k < n; ++k) {
            const double d = (Eigen::Vector2d(x, y) - point(roots[k])).squaredNorm();
            if (d < best_d) best_d = d, best = roots[k];
        }
        return best;
    }
};

inline double smoothstep(double e0, double e1, double x) {
    const double u = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return u * u * (3.0 - 2.0 * u);
}

// Fixed anatomy (mm).
inline constexpr double kArchEndS = 56.0;          // body runs over |s| <= this
inline constexpr double kBodyHeight = 26.0;        // crest (z = 0) to the inferior border
inline constexpr double kCorticalThickness = 1.75;
inline constexpr double kSuperellipsePower = 4.0;  // rounded-rectangle cross-section
// Buccolingual half-width of the body: 4 mm at the incisors, 5.5 mm at the molars.
inline double bodyHalfWidth(double s) { return 4.0 + 1.5 * smoothstep(10.0, 35.0, std::abs(s)); }

// Teeth along each side from the midline: mesiodistal widths (mm) of tooth 1..7 and root lengths.
inline constexpr std::array<double, 7> kToothWidth{5.0, 5.5, 7.0, 7.0, 7.0, 11.0, 10.5};
inline constexpr std::array<double, 7> kRootLength{9.0, 9.0, 11.0, 9.0, 9.0, 9.0, 9.0};  // below the crest
inline constexpr double kCrownTopZ = 6.5;
inline constexpr double kCementoEnamelZ = -1.0;
inline double toothCentreS(int index) {  // index 0..6 -> arc length of its centre on one side
    double s = 0;
    for (int i = 0; i < index; ++i) s += kToothWidth[static_cast<std::size_t>(i)];
    return s + 0.5 * kToothWidth[static_cast<std::size_t>(index)];
}

// Right mandibular canal: from near the posterior end to the mental foramen region.
inline constexpr double kCanalStartS = -54.0, kCanalEndS = -24.0, kCanalRadius = 1.4;
inline double canalDepth(double s) { return 12.2 - 0.01 * (s + 38.0) * (s + 38.0); }   // below the crest
inline double canalOffset(double s) { return -0.3 + 1.1 * (s - kCanalStartS) / (kCanalEndS - kCanalStartS); }

// Locating tube (tube frame): the arch shape at this height, over |s| <= kTubeEndS.
inline constexpr double kTubeZ = 9.5, kTubeRadius = 2.0, kTubeEndS = 50.0, kMountRadius = 2.5;

// Field of view (image frame, mm).
inline constexpr std::array<double, 3> kFovMin{-37.0, -8.0, -28.0};
inline constexpr std::array<double, 3> kFovMax{37.0, 52.0, 16.0};

}  // namespace trident::phantom::detail
