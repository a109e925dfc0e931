#pragma once
// An LED wand waved through the rig, for multi-camera calibration behind NIR filters (paper section
// 2.1.1 calibrates with a board; NIR trackers use a wand). The wand is a tool whose LEDs lie on its
// x axis at the given offsets (mm): rendered with ImageSimulator, its LEDs get exactly the blur, peak,
// read noise and quantisation of tool LEDs.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "trident/camera/rig.hpp"
#include "trident/sdk/tool.hpp"

namespace trident::image_simulation {

// A tool named `name` with one marker per offset at (offset, 0, 0).
ToolDefinition wandTool(const std::vector<double>& led_offsets_mm, const std::string& name = "wand");

struct WandSpreadSpec {
    double depth_min_mm = 560.0;   // wand centre depth in the world (middle camera) frame
    double depth_max_mm = 1360.0;  // (the working volume of BRIEF section 5 is 540-1380 mm)
    double max_out_of_plane_deg = 45.0;  // wand axis away from the plane facing the middle camera
    double margin_px = 15.0;       // every LED at least this far inside every camera's image
    double min_led_gap_px = 14.0;  // neighbouring LEDs at least this far apart in every image (no merging)
};

// n wand poses (wand -> world) spread over the working volume: depths stratified over
// [depth_min, depth_max], the centre at a random lateral position, a random in-plane angle and an
// out-of-plane tilt up to the limit; redrawn until every LED is visible and apart in every camera of
// `rig`. Deterministic with the seed. Throws trident::Error if a stratum cannot be filled.
std::vector<Eigen::Isometry3d> wandPosesForCalibration(const camera::CameraRig& rig,
                                                       const std::vector<double>& led_offsets_mm, int n,
                                                       std::uint64_t seed, const WandSpreadSpec& spread = {});

}  // namespace trident::image_simulation
