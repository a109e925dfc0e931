#pragma once
// Joint bundle adjustment of the rig (internal): every camera's intrinsics (fx, fy, cx, cy, k1, k2,
// p1, p2, k3; OpenCV's model), every camera's pose relative to the world camera and every board pose,
// over all corner observations, with a Huber loss (Ceres Solver); and the LED-wand variant (wand.hpp).
#include <array>
#include <string>
#include <vector>

namespace trident::camera_calibration::detail {

struct BaCamera {
    double intrinsics[9] = {};  // fx, fy, cx, cy, k1, k2, p1, p2, k3
    double pose[6] = {};        // world -> camera: angle-axis, t (mm)
    bool world = false;         // pose fixed at identity
};

struct BaObservation {
    int camera = 0, view = 0;
    double u = 0, v = 0;        // detected pixel
    double X = 0, Y = 0, Z = 0; // board frame, mm
};

struct BaResult {
    int iterations = 0;
    bool usable = false;
    std::string summary;
};

// views[v] = board -> world (angle-axis, t). Refines cameras and views in place.
BaResult bundleAdjust(std::vector<BaCamera>& cameras, std::vector<std::array<double, 6>>& views,
                      const std::vector<BaObservation>& observations, double huber_px, bool fix_k3,
                      int max_iterations);

// Projects a board point of view v into camera c (plain doubles, for the report).
void project(const BaCamera& camera, const std::array<double, 6>& view, const BaObservation& obs, double& u,
             double& v);

// One LED of the wand in one camera and frame.
struct WandBaObservation {
    int camera = 0, frame = 0, led = 0;
    double u = 0, v = 0;  // detected pixel
};

// LED-wand bundle adjustment: wands[f] = the position of the LED at offset 0 (mm, world) and the wand's
// unit direction (kept on the sphere), so every LED lies at p + offset d and the wand length is a hard
// constraint that fixes the scale. Camera poses are refined (the world camera's is fixed); intrinsics
// stay fixed unless refine_intrinsics (then fx, fy, cx, cy, k1, k2). Huber loss; refines in place.
BaResult bundleAdjustWand(std::vector<BaCamera>& cameras, std::vector<std::array<double, 6>>& wands,
                          const std::vector<double>& led_offsets_mm, const std::vector<WandBaObservation>& observations,
                          double huber_px, bool refine_intrinsics, int max_iterations);

// Projects the LED at offset_mm of wand pose `wand` into a camera.
void projectWand(const BaCamera& camera, const std::array<double, 6>& wand, double offset_mm, double& u, double& v);

}  // namespace trident::camera_calibration::detail
