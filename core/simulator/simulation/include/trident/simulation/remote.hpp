#pragma once
// Remote-controlled simulation, for QA consoles that run in the same process as the simulator (the
// clinical app's QA mode): a named channel through which the motion of a tool can be replaced while the
// simulator runs, and cameras blocked and unblocked.
//
// Site parameters of the pose-level simulator:
//   "remote": "qa"                                            the simulator listens to channel "qa"
//   {"tool": "handpiece", "type": "remote",                   a motion played through that channel;
//    "position": [x, y, z], "rotation_deg": [rx, ry, rz]}     until something is played it holds this pose
//
// With a channel the simulator is no longer a function of (seed, frame index) alone: what it plays
// depends on when the console played it.
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include "trident/simulation/motion.hpp"

namespace trident::simulation {

class RemoteChannel {
public:
    // Plays `motion` for `tool` from the next simulated pose on: that pose is the motion's time 0.
    void play(const std::string& tool, std::shared_ptr<const Motion> motion);
    // Forgets what was played for `tool` (its motion from the site file applies again).
    void clear(const std::string& tool);
    void setBlocked(const std::string& camera, bool blocked);
    std::set<std::string> blocked() const;
    // Pose of `tool` at simulator time `t_s`; nullopt when nothing was played for it.
    std::optional<Eigen::Isometry3d> poseAt(const std::string& tool, double t_s);
    // How many motions were played on this channel so far (for consoles waiting on the simulator).
    std::uint64_t plays() const;
    // Simulator seconds the motion playing for `tool` has been played (0 until its first pose; nullopt when
    // nothing was played for it), for consoles waiting for a scripted motion to finish.
    std::optional<double> playedSeconds(const std::string& tool) const;
    // A simulated device fault (a pulled cable): while set, the simulator's next frame throws a
    // DeviceError with `message`, so the tracker stops as a real disconnect would. Empty clears it.
    void setFault(const std::string& message);
    std::optional<std::string> fault() const;

private:
    struct Playing {
        std::shared_ptr<const Motion> motion;
        std::optional<double> start_s;  // simulator time of its first pose
        double last_s = 0.0;            // and of its latest
    };
    mutable std::mutex mutex_;
    std::map<std::string, Playing> playing_;
    std::set<std::string> blocked_;
    std::optional<std::string> fault_;
    std::uint64_t plays_ = 0;
};

// The process-wide channel called `name`, created on first use.
std::shared_ptr<RemoteChannel> remoteChannel(const std::string& name);

// A motion that plays whatever `channel` plays for `tool`, holding `initial` until then.
std::unique_ptr<Motion> makeRemote(std::shared_ptr<RemoteChannel> channel, std::string tool,
                                   const Eigen::Isometry3d& initial);

}  // namespace trident::simulation
