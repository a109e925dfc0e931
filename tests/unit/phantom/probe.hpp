#pragma once
// Small volume probes for the phantom tests.
#include <Eigen/Core>
#include <cmath>
#include <functional>

#include "trident/sdk/volume.hpp"

namespace trident::test {

inline double voxelAt(const Volume& v, int i, int j, int k) {
    i = std::clamp(i, 0, v.dims.x() - 1);
    j = std::clamp(j, 0, v.dims.y() - 1);
    k = std::clamp(k, 0, v.dims.z() - 1);
    return v.voxels[static_cast<std::size_t>(i) +
                    static_cast<std::size_t>(v.dims.x()) *
                        (static_cast<std::size_t>(j) + static_cast<std::size_t>(v.dims.y()) * static_cast<std::size_t>(k))];
}

// Trilinear HU at a point (axis-aligned volumes).
inline double sampleHu(const Volume& v, const Eigen::Vector3d& p) {
    const Eigen::Vector3d g = (p - v.origin).cwiseQuotient(v.spacing);
    const Eigen::Vector3i b = g.array().floor().cast<int>();
    const Eigen::Vector3d f = g - b.cast<double>();
    double out = 0;
    for (int c = 0; c < 8; ++c) {
        const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
        const double w = (dx ? f.x() : 1 - f.x()) * (dy ? f.y() : 1 - f.y()) * (dz ? f.z() : 1 - f.z());
        out += w * voxelAt(v, b.x() + dx, b.y() + dy, b.z() + dz);
    }
    return out;
}

// Calls f(position, HU) for every voxel whose centre is within `radius` of `c`.
inline void forBall(const Volume& v, const Eigen::Vector3d& c, double radius,
                    const std::function<void(const Eigen::Vector3d&, double)>& f) {
    const Eigen::Vector3d lo = (c.array() - radius - v.origin.array()) / v.spacing.array();
    const Eigen::Vector3d hi = (c.array() + radius - v.origin.array()) / v.spacing.array();
    for (int k = std::max(0, int(std::ceil(lo.z()))); k <= std::min(v.dims.z() - 1, int(std::floor(hi.z()))); ++k)
        for (int j = std::max(0, int(std::ceil(lo.y()))); j <= std::min(v.dims.y() - 1, int(std::floor(hi.y()))); ++j)
            for (int i = std::max(0, int(std::ceil(lo.x()))); i <= std::min(v.dims.x() - 1, int(std::floor(hi.x()))); ++i) {
                const Eigen::Vector3d p = v.origin + v.spacing.cwiseProduct(Eigen::Vector3d(i, j, k));
                if ((p - c).norm() <= radius) f(p, voxelAt(v, i, j, k));
            }
}

}  // namespace trident::test
