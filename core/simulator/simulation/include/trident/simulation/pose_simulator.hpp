#pragma once
// Pose-level tracker simulation: scripted tool motion with pose noise and dropouts, deterministic
// with a seed. Frame i depends only on (seed, i), so any frame can be regenerated.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "trident/sdk/config.hpp"
#include "trident/sdk/tool.hpp"
#include "trident/sdk/tracker.hpp"
#include "trident/simulation/motion.hpp"
#include "trident/simulation/remote.hpp"

namespace trident::simulation {

struct PoseNoise {
    double position_mm = 0.02;   // per-axis sigma of the translation
    double rotation_deg = 0.01;  // sigma of the rotation angle about a random axis
};

struct ToolScript {
    std::string tool;
    std::shared_ptr<const Motion> motion;
};

struct PoseSimulatorSettings {
    double rate_hz = 60.0;
    bool realtime = true;  // pace frames at rate_hz in wall time; otherwise as fast as asked
    std::uint64_t seed = 1;
    PoseNoise noise;
    double dropout_probability = 0.0;  // per tool and frame: reported MISSING
    std::vector<std::string> cameras = {"left", "middle", "right"};
    std::vector<ToolScript> scripts;
    // "remote": the channel a QA console steers tools and blocks cameras through (remote.hpp); null: none.
    // A blocked camera is reported BLOCKED and left out of every pose's cameras_used; a pose seen by
    // fewer than two cameras is MISSING, else DEGRADED.
    std::shared_ptr<RemoteChannel> remote;
};

// Reads the simulator's parameters (see docs/plugin-guide.md); errors name the JSON path.
PoseSimulatorSettings parsePoseSimulatorSettings(const PluginConfig& config, const std::vector<ToolDefinition>& tools);

class PoseSimulator {
public:
    explicit PoseSimulator(PoseSimulatorSettings settings);

    const PoseSimulatorSettings& settings() const { return settings_; }
    // Ground truth tool -> tracker at frame `index`.
    Eigen::Isometry3d truth(const std::string& tool, std::uint64_t index) const;
    // The measured frame: truth plus noise, dropouts as MISSING. Timestamps are left to the caller.
    // Throws DeviceError while the remote channel has a fault set (RemoteChannel::setFault).
    TrackingFrame frame(std::uint64_t index) const;

private:
    const ToolScript& script(const std::string& tool) const;
    PoseSimulatorSettings settings_;
};

}  // namespace trident::simulation
