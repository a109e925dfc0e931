#pragma once
// HU sampling through a Volume's geometry: x_lps = origin + direction * diag(spacing) * ijk.
#include <Eigen/Core>
#include <optional>

#include "trident/sdk/volume.hpp"

namespace trident::planning {

// Checks that the volume is usable for sampling (dims > 0, voxel count, spacing > 0, invertible
// direction); throws ConfigError("volume <uid>", ...) otherwise.
void validateVolume(const trident::Volume& volume);

// Continuous voxel index (i, j, k) of an LPS point.
Eigen::Vector3d lpsToIndex(const trident::Volume& volume, const Eigen::Vector3d& lps_mm);
Eigen::Vector3d indexToLps(const trident::Volume& volume, const Eigen::Vector3d& ijk);

// True when the point lies within half a voxel of the voxel-centre grid.
bool insideVolume(const trident::Volume& volume, const Eigen::Vector3d& lps_mm);

// Trilinear HU at an LPS point; nullopt outside the volume (see insideVolume). Within the outer
// half voxel the nearest grid values are used.
std::optional<double> sampleHu(const trident::Volume& volume, const Eigen::Vector3d& lps_mm);

}  // namespace trident::planning
