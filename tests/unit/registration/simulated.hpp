#pragma once
// Simulated ground truth for the registration tests: rigid transforms, fiducial layouts, noise and
// small CT volumes with partial-volume beads and distractors.
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "trident/sdk/volume.hpp"

namespace trident::test {

inline Eigen::Isometry3d randomRigid(std::mt19937& rng, double max_translation_mm = 200.0) {
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_real_distribution<double> u(-max_translation_mm, max_translation_mm);
    Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
    q.normalize();
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = q.toRotationMatrix();
    t.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
    return t;
}

// Six fiducials of a U-shaped tube around a lower jaw (mm), deliberately asymmetric.
inline std::vector<Eigen::Vector3d> uTubeFiducials() {
    return {{-25, 0, 0}, {-20, 18, 4}, {-6, 30, 0}, {9, 29, 5}, {21, 17, -2}, {26, -3, 3}};
}

// The U-tube's six plus two fiducials inside the arch: eight, asymmetric.
inline std::vector<Eigen::Vector3d> eightFiducials() {
    auto f = uTubeFiducials();
    f.push_back({-12, 8, 9});
    f.push_back({11, 12, -6});
    return f;
}

// Per-axis Gaussian noise with 3D RMS `rms_mm` (sigma = rms / sqrt 3 per axis).
inline Eigen::Vector3d noise3(std::mt19937& rng, double rms_mm) {
    std::normal_distribution<double> n(0.0, rms_mm / std::sqrt(3.0));
    return {n(rng), n(rng), n(rng)};
}

// A volume filled with `background_hu`, plus objects given as occupancy functions of an LPS point
// (true inside) with their HU, rendered with sub x sub x sub supersampling (partial volume), and
// Gaussian noise.
struct VolumeObject {
    std::function<bool(const Eigen::Vector3d&)> inside;
    double hu = 3000;
    Eigen::Vector3d lo, hi;  // LPS bounding box (axis-aligned in LPS)
};

inline Eigen::Vector3d voxelToLps(const Volume& v, const Eigen::Vector3d& ijk) {
    return v.origin + v.direction * ijk.cwiseProduct(v.spacing);
}

inline Volume renderVolume(const Eigen::Vector3i& dims, const Eigen::Vector3d& spacing, const Eigen::Vector3d& origin,
                           const Eigen::Matrix3d& direction, const std::vector<VolumeObject>& objects,
                           double background_hu, double noise_hu, std::mt19937& rng, int sub = 5) {
    Volume v;
    v.dims = dims;
    v.spacing = spacing;
    v.origin = origin;
    v.direction = direction;
    std::vector<double> hu(static_cast<std::size_t>(dims.prod()), background_hu);
    const auto idx = [&](int i, int j, int k) {
        return static_cast<std::size_t>(i) + static_cast<std::size_t>(dims.x()) *
                                                 (static_cast<std::size_t>(j) + static_cast<std::size_t>(dims.y()) * static_cast<std::size_t>(k));
    };
    const Eigen::Matrix3d to_ijk = (direction * spacing.asDiagonal()).inverse();
    for (const auto& o : objects) {
        // Voxel range covering the object's box (all 8 corners mapped).
        Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
        for (int c = 0; c < 8; ++c) {
            const Eigen::Vector3d corner((c & 1) ? o.hi.x() : o.lo.x(), (c & 2) ? o.hi.y() : o.lo.y(), (c & 4) ? o.hi.z() : o.lo.z());
            const Eigen::Vector3d ijk = to_ijk * (corner - origin);
            lo = lo.cwiseMin(ijk);
            hi = hi.cwiseMax(ijk);
        }
        for (int k = std::max(0, int(std::floor(lo.z())) - 1); k <= std::min(dims.z() - 1, int(std::ceil(hi.z())) + 1); ++k)
            for (int j = std::max(0, int(std::floor(lo.y())) - 1); j <= std::min(dims.y() - 1, int(std::ceil(hi.y())) + 1); ++j)
                for (int i = std::max(0, int(std::floor(lo.x())) - 1); i <= std::min(dims.x() - 1, int(std::ceil(hi.x())) + 1); ++i) {
                    int in = 0;
                    for (int a = 0; a < sub; ++a)
                        for (int b = 0; b < sub; ++b)
                            for (int c = 0; c < sub; ++c) {
                                const Eigen::Vector3d ijk(i - 0.5 + (a + 0.5) / sub, j - 0.5 + (b + 0.5) / sub,
                                                          k - 0.5 + (c + 0.5) / sub);
                                if (o.inside(voxelToLps(v, ijk))) ++in;
                            }
                    const double f = double(in) / (sub * sub * sub);
                    auto& h = hu[idx(i, j, k)];
                    h = h * (1.0 - f) + o.hu * f;
                }
    }
    std::normal_distribution<double> n(0.0, noise_hu);
    v.voxels.resize(hu.size());
    for (std::size_t i = 0; i < hu.size(); ++i) {
        v.voxels[i] = static_cast<std::int16_t>(std::lround(std::clamp(hu[i] + (noise_hu > 0 ? n(rng) : 0.0), -32768.0, 32767.0)));
    }
    return v;
}

inline VolumeObject ball(const Eigen::Vector3d& c, double diameter, double hu = 3000) {
    const double r = 0.5 * diameter;
    return {[c, r](const Eigen::Vector3d& p) { return (p - c).squaredNorm() <= r * r; }, hu,
            c - Eigen::Vector3d::Constant(r), c + Eigen::Vector3d::Constant(r)};
}

inline VolumeObject box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double hu = 3000) {
    return {[lo, hi](const Eigen::Vector3d& p) { return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all(); },
            hu, lo, hi};
}

// A rod from a to b of the given diameter.
inline VolumeObject rod(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double diameter, double hu = 3000) {
    const double r = 0.5 * diameter;
    return {[a, b, r](const Eigen::Vector3d& p) {
                const Eigen::Vector3d ab = b - a;
                const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
                return (p - (a + t * ab)).squaredNorm() <= r * r;
            },
            hu, a.cwiseMin(b) - Eigen::Vector3d::Constant(r), a.cwiseMax(b) + Eigen::Vector3d::Constant(r)};
}

}  // namespace trident::test
