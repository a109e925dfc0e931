#include "trident/planning/volume_sampling.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "trident/sdk/errors.hpp"

namespace trident::planning {
namespace {

std::string label(const trident::Volume& v) { return "volume " + (v.series_uid.empty() ? "(no series UID)" : v.series_uid); }

double voxel(const trident::Volume& v, int i, int j, int k) {
    const auto idx = static_cast<std::size_t>(i) +
                     static_cast<std::size_t>(v.dims.x()) *
                         (static_cast<std::size_t>(j) + static_cast<std::size_t>(v.dims.y()) * static_cast<std::size_t>(k));
    return v.voxels[idx];
}

}  // namespace

void validateVolume(const trident::Volume& v) {
    if ((v.dims.array() <= 0).any()) throw ConfigError(label(v), "has no voxels (dims must be > 0)");
    const auto n = static_cast<std::size_t>(v.dims.x()) * static_cast<std::size_t>(v.dims.y()) *
                   static_cast<std::size_t>(v.dims.z());
    if (v.voxels.size() != n) {
        throw ConfigError(label(v), "holds " + std::to_string(v.voxels.size()) + " voxels, dims say " +
                                        std::to_string(n));
    }
    if (!v.spacing.allFinite() || (v.spacing.array() <= 0).any())
        throw ConfigError(label(v), "spacing must be finite and > 0");
    if (!v.origin.allFinite() || !v.direction.allFinite() || std::abs(v.direction.determinant()) < 1e-6)
        throw ConfigError(label(v), "direction must be an invertible matrix and origin finite");
}

Eigen::Vector3d lpsToIndex(const trident::Volume& v, const Eigen::Vector3d& p) {
    const Eigen::Matrix3d m = v.direction * v.spacing.asDiagonal();
    return m.inverse() * (p - v.origin);
}

Eigen::Vector3d indexToLps(const trident::Volume& v, const Eigen::Vector3d& ijk) {
    return v.origin + v.direction * v.spacing.asDiagonal() * ijk;
}

bool insideVolume(const trident::Volume& v, const Eigen::Vector3d& p) {
    const Eigen::Vector3d ijk = lpsToIndex(v, p);
    for (int a = 0; a < 3; ++a) {
        if (!(ijk[a] >= -0.5 && ijk[a] <= v.dims[a] - 0.5)) return false;
    }
    return true;
}

std::optional<double> sampleHu(const trident::Volume& v, const Eigen::Vector3d& p) {
    const Eigen::Vector3d ijk = lpsToIndex(v, p);
    int i0[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
        if (!(ijk[a] >= -0.5 && ijk[a] <= v.dims[a] - 0.5)) return std::nullopt;
        const double c = std::clamp(ijk[a], 0.0, static_cast<double>(v.dims[a] - 1));
        i0[a] = std::min(static_cast<int>(std::floor(c)), std::max(v.dims[a] - 2, 0));
        f[a] = v.dims[a] > 1 ? c - i0[a] : 0.0;
    }
    const int i1 = std::min(i0[0] + 1, v.dims.x() - 1), j1 = std::min(i0[1] + 1, v.dims.y() - 1),
              k1 = std::min(i0[2] + 1, v.dims.z() - 1);
    const auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
    const double c00 = lerp(voxel(v, i0[0], i0[1], i0[2]), voxel(v, i1, i0[1], i0[2]), f[0]);
    const double c10 = lerp(voxel(v, i0[0], j1, i0[2]), voxel(v, i1, j1, i0[2]), f[0]);
    const double c01 = lerp(voxel(v, i0[0], i0[1], k1), voxel(v, i1, i0[1], k1), f[0]);
    const double c11 = lerp(voxel(v, i0[0], j1, k1), voxel(v, i1, j1, k1), f[0]);
    return lerp(lerp(c00, c10, f[1]), lerp(c01, c11, f[1]), f[2]);
}

}  // namespace trident::planning
