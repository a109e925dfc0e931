#pragma once
// How much a set of rotations varies: what a pivot calibration needs (rotation about at least two
// independent axes) and what it refuses when missing.
#include <Eigen/Core>
#include <vector>

namespace trident::instrument_calibration {

struct RotationSpread {
    // The mean rotation: the chordal L2 mean, sum of R_i projected onto SO(3) by SVD.
    Eigen::Matrix3d mean_rotation = Eigen::Matrix3d::Identity();
    // Largest angle between any rotation and the mean rotation (deg). This is the number the
    // minimum spread of a pivot calibration is checked against; a pivot with a +-30 deg tilt
    // measures about 30 deg (plus any spin about the shaft).
    double max_deg = 0.0;
    // RMS angle about each principal axis of the rotation vectors log(mean^T R_i), largest first
    // (deg). A small second value means the rotations are mostly about one axis: the tip offset
    // along that axis is then poorly determined.
    Eigen::Vector3d principal_deg = Eigen::Vector3d::Zero();
    // The principal axes as columns, in the order of principal_deg (directions of the rotation
    // vectors log(mean^T R_i), i.e. tool-frame axes).
    Eigen::Matrix3d principal_axes = Eigen::Matrix3d::Identity();
};

// Empty input gives the default (zero spread).
RotationSpread measureRotationSpread(const std::vector<Eigen::Matrix3d>& rotations);

}  // namespace trident::instrument_calibration
