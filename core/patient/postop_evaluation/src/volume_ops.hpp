#pragma once
// Internal helpers on trident::Volume shared by the registration, the implant finder and the figures.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "trident/sdk/volume.hpp"

namespace trident::postop_evaluation::detail {

// Continuous voxel index of an LPS point, and back.
Eigen::Vector3d toIndex(const Volume& v, const Eigen::Vector3d& p);
Eigen::Vector3d toPoint(const Volume& v, const Eigen::Vector3d& ijk);
// Trilinear HU at an LPS point; `outside` when the point is not inside the voxel-centre grid.
double sample(const Volume& v, const Eigen::Vector3d& p, double outside = -1000.0);
bool inside(const Volume& v, const Eigen::Vector3d& p);
// The sub-volume of the voxels whose centres lie in the LPS box [centre - half, centre + half]
// (with the volume's direction); empty dims when the box misses the volume.
Volume crop(const Volume& v, const Eigen::Vector3d& centre, const Eigen::Vector3d& half);
// 1 where the voxel is at least `metal_hu` or within `margin_mm` of such a voxel, else 0.
std::vector<unsigned char> metalMask(const Volume& v, double metal_hu, double margin_mm);
// The 8 corners and the centre of the voxel-centre grid, LPS.
std::vector<Eigen::Vector3d> cornersAndCentre(const Volume& v);
// "1.234" as refusal messages print numbers.
std::string num(double v);

}  // namespace trident::postop_evaluation::detail
