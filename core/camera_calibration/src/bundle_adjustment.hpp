#pragma once
// Joint bundle adjustment of the rig (internal): every camera's intrinsics (fx, fy, cx, cy, k1, k2,
// p1, p2, k3; OpenCV's model), every camera's pose relative to the world camera and every board pose,
// over all corner observations, with a Huber loss (Ceres Solver).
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

}  // namespace trident::camera_calibration::detail
