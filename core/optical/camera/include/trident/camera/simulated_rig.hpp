#pragma once
// The simulated trinocular rig of BRIEF section 5 (the paper's hardware).
//
// World frame = middle camera frame: +z along the middle camera's optical axis, +x to the right
// and +y down in its image. Collinear (default): optical centres at (-b, 0, 0), (0, 0, 0), (b, 0, 0)
// on a straight bar. Triangular: the middle camera sits middle_rise_mm above the bar line, i.e. the
// left and right centres are at (-/+b, +rise, 0) in the middle frame (y is down). Every camera aims
// at the verge point (0, 0, verge_distance_mm) with its x axis horizontal (perpendicular to world y).
#include <Eigen/Core>
#include <string>

#include "trident/camera/rig.hpp"

namespace trident::camera {

struct RigSpec {
    double baseline_mm = 250.0;        // distance between neighbouring cameras along the bar
    double verge_distance_mm = 900.0;  // verge point in front of the middle camera
    int width_px = 2048;
    int height_px = 1088;
    double pixel_pitch_mm = 0.0055;  // 5.5 um
    double focal_mm = 16.0;          // fx = fy = focal / pitch ~ 2909.09 px
    Distortion dist = {-0.05, 0.02, 0.0, 0.0, 0.0};
    bool triangular = false;
    double middle_rise_mm = 150.0;  // triangular only
};

// Intrinsics of the spec: principal point at the image centre ((w-1)/2, (h-1)/2).
Intrinsics simulatedIntrinsics(const RigSpec& spec);
// Cameras left, middle, right (in this order). Throws std::invalid_argument on a bad spec.
CameraRig makeSimulatedRig(const RigSpec& spec = {});
// A camera at `center` aiming at `target`, x axis perpendicular to the world y axis.
CameraModel makeLookAtCamera(std::string name, const Intrinsics& intrinsics, const Eigen::Vector3d& center,
                             const Eigen::Vector3d& target);

}  // namespace trident::camera
