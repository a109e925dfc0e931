#pragma once
// The tools and parameter wrapper shared by the pose-simulator tests.
#include <string>
#include <vector>

#include "trident/simulation/pose_simulator.hpp"

namespace trident::simulation::fixture {

// A three-LED probe with its tip 120 mm below the first LED, and a four-LED reference.
inline std::vector<ToolDefinition> probeAndReference() {
    ToolDefinition probe;
    probe.name = "probe";
    probe.markers = {{0, 0, 0}, {50, 0, 0}, {0, 40, 0}};
    probe.tip = Eigen::Vector3d(0, 0, -120);
    ToolDefinition ref;
    ref.name = "reference";
    ref.markers = {{0, 0, 0}, {52, 0, 0}, {0, 71, 0}, {41, 58, 12}};
    return {probe, ref};
}

// Simulator parameters as a site's /tracker/params.
inline PluginConfig trackerParams(const std::string& json) { return {json, "site.json", "/tracker/params", {}, {}}; }

}  // namespace trident::simulation::fixture
