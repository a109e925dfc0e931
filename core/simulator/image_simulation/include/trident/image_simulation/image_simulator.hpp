#pragma once
// Image-level simulation of the trinocular NIR rig (BRIEF section 5): active LEDs rendered through
// each camera's model as blurred discs near saturation on a dark background with read noise, plus
// spurious reflections and faults (a blocked camera, a masked region, hidden markers, desync).
// Deterministic: frame i depends only on (seed, i). Exports the ground truth beside the images.
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "trident/camera/rig.hpp"
#include "trident/sdk/image.hpp"
#include "trident/sdk/tool.hpp"

namespace trident::image_simulation {

struct LedSpec {
    double diameter_mm = 3.0;    // emitting disc, seen face-on
    double peak_dn = 235.0;      // 8-bit DN above background at the disc's centre (near saturation)
    double blur_sigma_px = 0.7;  // optics and defocus blur (Gaussian sigma)
};

struct SensorSpec {
    double background_dn = 10.0;  // dark level, 8-bit DN
    double read_noise_dn = 2.0;   // Gaussian sigma, 8-bit DN
    bool sixteen_bit = false;     // Mono16 output: 8-bit scale x 256 (12-bit sensors pad the same way)
};

struct SpuriousSpec {
    int count = 0;                  // reflections per camera and frame (fixed)
    double radius_px_min = 1.5, radius_px_max = 4.0;
    double peak_dn_min = 40.0, peak_dn_max = 200.0;
    double elongation_max = 3.0;    // streaks up to this axis ratio
};

// A rectangle of the image hidden behind something at a given grey level (a hand, a drape).
struct Mask {
    int x = 0, y = 0, width = 0, height = 0;
    double level_dn = 35.0;
};

struct Faults {
    std::set<std::string> blocked_cameras;              // frame delivered, nothing visible
    std::set<std::string> missing_cameras;              // no frame at all
    std::map<std::string, std::vector<Mask>> masks;     // per camera
    std::set<std::pair<std::string, int>> hidden_markers;  // (tool, marker index) in every camera
    std::map<std::string, std::int64_t> trigger_offset;    // per camera: trigger index skew (desync)
    std::map<std::string, double> timestamp_offset_ms;     // per camera: timestamp skew (desync)
};

struct ImageSimulatorSettings {
    LedSpec led;
    SensorSpec sensor;
    SpuriousSpec spurious;
    double rate_hz = 30.0;
    std::uint64_t seed = 1;
};

struct PlacedTool {
    ToolDefinition tool;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // tool -> world (middle camera)
};

struct MarkerTruth {
    std::string tool;
    int index = 0;
    Eigen::Vector3d world = Eigen::Vector3d::Zero();
    // Per camera: the true (distorted) pixel of the LED centre, and whether it was rendered there.
    std::map<std::string, Eigen::Vector2d> pixel;
    std::map<std::string, bool> visible;
};

struct SpuriousTruth {
    std::string camera;
    Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

struct TripletTruth {
    std::uint64_t index = 0;
    std::vector<MarkerTruth> markers;
    std::vector<SpuriousTruth> spurious;
    std::map<std::string, Eigen::Isometry3d> tool_poses;  // tool -> world
};

struct RenderedTriplet {
    FrameSet frames;
    TripletTruth truth;
};

class ImageSimulator {
public:
    ImageSimulator(camera::CameraRig rig, ImageSimulatorSettings settings);

    const camera::CameraRig& rig() const { return rig_; }
    const ImageSimulatorSettings& settings() const { return settings_; }

    RenderedTriplet render(const std::vector<PlacedTool>& tools, std::uint64_t index, const Faults& faults = {}) const;

    // Apparent LED radius (px) at a world point in a camera.
    double ledRadiusPx(const camera::CameraModel& cam, const Eigen::Vector3d& world) const;
    // Noise-free signal (DN above background) at the weakest point of the straight path between the
    // image centres of two LEDs in a camera, from both blurred discs. Where it stays above a detector's
    // threshold (less its noise margin), the two discs are one connected blob. 0 when either LED is behind.
    double bridgeSignalDn(const camera::CameraModel& cam, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

private:
    void renderCamera(const camera::CameraModel& cam, std::size_t cam_index, const std::vector<PlacedTool>& tools,
                      std::uint64_t index, const Faults& faults, CameraFrame& frame, TripletTruth& truth) const;

    camera::CameraRig rig_;
    ImageSimulatorSettings settings_;
    std::vector<float> noise_;  // pre-drawn unit Gaussian noise, read from a per-frame random offset
};

// Ground truth as JSON text (markers with world and per-camera pixels, tool poses row-major).
std::string truthToJson(const TripletTruth& truth);

}  // namespace trident::image_simulation
