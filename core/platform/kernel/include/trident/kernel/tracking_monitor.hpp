#pragma once
// Watches tracking frames: publishes tool and camera status changes on the event bus, measures
// the frame rate and each tool's rate of usable poses, and reports a pose that has aged STALE.
#include <deque>
#include <map>
#include <set>
#include <string>

#include "trident/kernel/events.hpp"
#include "trident/sdk/tracker.hpp"

namespace trident::kernel {

struct ToolSummary {
    ToolStatus status = ToolStatus::MISSING;  // STALE when the last usable pose is too old
    double usable_rate_hz = 0.0;              // usable poses per second over the window
    std::optional<RigidTransform> pose;       // the current pose, only while status is usable
    std::optional<double> fre_mm;
};

class TrackingMonitor {
public:
    // A usable pose older than `stale_after_s` at query time is reported STALE.
    explicit TrackingMonitor(EventBus& bus, double window_s = 1.0, double stale_after_s = 0.1)
        : bus_(bus), window_s_(window_s), stale_after_s_(stale_after_s) {}

    // A pose whose frames are not <tool name> -> tracker is not used, and raises an alarm.
    void observe(const TrackingFrame& frame);

    // Publishes a `tool_status` warning once when a tool's last usable pose turns STALE at `now`
    // (a stream that stopped, a stalled tracker); the next usable pose publishes its status again.
    // Call it from the loop that shows or uses the poses, between frames too.
    void publishStale(SteadyClock::time_point now);

    std::uint64_t frames() const { return frames_; }
    // Rates over the window that ends at `now`: they fall to 0 when frames stop coming.
    double frameRateHz(SteadyClock::time_point now) const;
    // Tool summaries as of `now` (the time of the display or decision that uses them).
    std::map<std::string, ToolSummary> tools(SteadyClock::time_point now) const;
    const std::map<std::string, CameraStatus>& cameras() const { return cameras_; }

private:
    void prune(SteadyClock::time_point now);
    bool isStale(const std::string& tool, SteadyClock::time_point now) const;
    double rateHz(const std::deque<SteadyClock::time_point>& times, SteadyClock::time_point now) const;

    EventBus& bus_;
    double window_s_;
    double stale_after_s_;
    std::uint64_t frames_ = 0;
    std::deque<SteadyClock::time_point> frame_times_;
    std::map<std::string, std::deque<SteadyClock::time_point>> usable_times_;
    std::map<std::string, ToolSummary> tools_;
    std::map<std::string, SteadyClock::time_point> last_usable_;
    std::set<std::string> stale_published_;
    std::map<std::string, CameraStatus> cameras_;
};

}  // namespace trident::kernel
