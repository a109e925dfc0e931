#pragma once
// A simulated tracking scene: rig, tools with scripted motion, rendering settings and faults.
// Read from JSON (every error names the field) or the BRIEF section 5 default: a T-type handpiece
// (3 LEDs) pivoting and a jaw reference template (4 LEDs) 900 mm in front of the middle camera.
#include <filesystem>
#include <memory>

#include "trident/camera/simulated_rig.hpp"
#include "trident/config/json_reader.hpp"
#include "trident/image_simulation/image_simulator.hpp"
#include "trident/simulation/pose_simulator.hpp"

namespace trident::image_simulation {

// The templates of resources/tools/ (handpiece_t.json, reference_jaw.json).
ToolDefinition defaultHandpiece();
ToolDefinition defaultReference();

struct Scene {
    camera::RigSpec rig_spec;
    camera::CameraRig rig;
    std::vector<ToolDefinition> tools;
    simulation::PoseSimulatorSettings motion;  // motion scripts (and optional pose noise, normally 0)
    ImageSimulatorSettings image;
    Faults faults;

    // The tools placed at frame `index` (true poses).
    std::vector<PlacedTool> placed(std::uint64_t index) const;
};

// Default scene: collinear rig, handpiece pivoting at (0, 20, 900) with a 30 degree cone, the
// reference static at (40, 80, 880), `spurious` reflections per camera.
Scene defaultScene(int spurious = 3, std::uint64_t seed = 1);

// Reads a scene file: {"rig": {"baseline_mm", "verge_distance_mm", "triangular", "distortion"},
// "tools": [file | inline, ...], "motions": [... as the simulated_tracker's ...], "rate_hz", "seed",
// "led": {...}, "sensor": {...}, "spurious": {...}, "faults": {"blocked_cameras": [...],
// "missing_cameras": [...], "hidden_markers": [{"tool", "marker"}], "masks": [{"camera", "x", "y",
// "width", "height", "level_dn"}], "trigger_offset": {camera: n}, "timestamp_offset_ms": {camera: ms}}}.
// Missing sections take the defaults of defaultScene().
Scene readScene(const config::JsonReader& root, const std::filesystem::path& base_dir);
Scene loadScene(const std::filesystem::path& file);

}  // namespace trident::image_simulation
