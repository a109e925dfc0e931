#pragma once
// The scanner's point spread: a Gaussian blur of an HU volume, with ITK (kept to its own translation unit:
// ITK bundles an Eigen that clashes with the system one).
#include <array>
#include <cstdint>
#include <vector>

namespace trident::phantom::detail {

// Blurs `voxels` (x fastest, `dims` voxels of `voxel_mm`) with a Gaussian of `sigma_mm`, in place.
void gaussianBlur(std::vector<std::int16_t>& voxels, const std::array<int, 3>& dims, double voxel_mm, double sigma_mm);

}  // namespace trident::phantom::detail
