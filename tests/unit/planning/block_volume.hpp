#pragma once
// Small in-memory volumes for the planning tests.
#include <Eigen/Core>
#include <cmath>
#include <functional>

#include "trident/sdk/volume.hpp"

namespace trident::test {

// A volume whose voxel (i, j, k) holds the mean of hu(x) over the voxel (3 x 3 x 3 samples: partial
// volume, as a scanner sees it) around its centre x = origin + direction*diag(spacing)*ijk.
inline Volume makeVolume(const Eigen::Vector3i& dims, const Eigen::Vector3d& spacing, const Eigen::Vector3d& origin,
                         const Eigen::Matrix3d& direction, const std::function<double(const Eigen::Vector3d&)>& hu,
                         const std::string& uid = "1.2.826.0.1.3680043.9.7777.1") {
    const Eigen::Matrix3d m = direction * spacing.asDiagonal();
    Volume v;
    v.series_uid = uid;
    v.modality = "CT";
    v.dims = dims;
    v.spacing = spacing;
    v.origin = origin;
    v.direction = direction;
    v.voxels.resize(static_cast<std::size_t>(dims.prod()));
    std::size_t n = 0;
    for (int k = 0; k < dims.z(); ++k)
        for (int j = 0; j < dims.y(); ++j)
            for (int i = 0; i < dims.x(); ++i) {
                double sum = 0;
                for (int c = -1; c <= 1; ++c)
                    for (int b = -1; b <= 1; ++b)
                        for (int a = -1; a <= 1; ++a)
                            sum += hu(origin + m * Eigen::Vector3d(i + a / 3.0, j + b / 3.0, k + c / 3.0));
                v.voxels[n++] = static_cast<std::int16_t>(std::lround(sum / 27.0));
            }
    return v;
}

// The bone block: bone (1000 HU) for |x| < kHalfWidth and z < 0 (crest at z = 0, +z superior), soft
// tissue (40 HU) beside it, air above; a nerve canal (40 HU) of radius kCanalRadius along y at
// x = 0, z = kCanalZ. 0.5 mm voxels.
inline constexpr double kHalfWidth = 6.0;
inline constexpr double kCanalZ = -14.0;
inline constexpr double kCanalRadius = 1.2;
inline constexpr double kBoneHu = 1000.0;

inline double blockHu(const Eigen::Vector3d& x) {
    if (x.z() > 0) return -1000.0;
    if (std::abs(x.x()) > kHalfWidth) return 40.0;
    if (std::hypot(x.x(), x.z() - kCanalZ) < kCanalRadius) return 40.0;
    return kBoneHu;
}

inline Volume boneBlock(const std::string& uid = "1.2.826.0.1.3680043.9.7777.1") {
    return makeVolume({62, 62, 70}, {0.5, 0.5, 0.5}, {-15.25, -15.25, -29.75}, Eigen::Matrix3d::Identity(), blockHu,
                      uid);
}

}  // namespace trident::test
