#pragma once
// Watches tracking frames: publishes tool and camera status changes on the event bus and
// measures each tool's rate of usable poses.
#include <deque>
#include <map>
#include <string>

#include "trident/kernel/events.hpp"
#include "trident/sdk/tracker.hpp"

namespace trident::kernel {

struct ToolSummary {
    ToolStatus status = ToolStatus::MISSING;
    double usable_rate_hz = 0.0;  // usable poses per second over the window
    std::optional<RigidTransform> last_pose;
    std::optional<double> fre_mm;
};

class TrackingMonitor {
public:
    explicit TrackingMonitor(EventBus& bus, double window_s = 1.0) : bus_(bus), window_s_(window_s) {}

    void observe(const TrackingFrame& frame);

    std::uint64_t frames() const { return frames_; }
    double frameRateHz() const;
    std::map<std::string, ToolSummary> tools() const;
    const std::map<std::string, CameraStatus>& cameras() const { return cameras_; }

private:
    void prune(SteadyClock::time_point now);

    EventBus& bus_;
    double window_s_;
    std::uint64_t frames_ = 0;
    std::deque<SteadyClock::time_point> frame_times_;
    std::map<std::string, std::deque<SteadyClock::time_point>> usable_times_;
    std::map<std::string, ToolSummary> tools_;
    std::map<std::string, CameraStatus> cameras_;
};

}  // namespace trident::kernel
