#include "trident/kernel/tracking_monitor.hpp"

namespace trident::kernel {

void TrackingMonitor::observe(const TrackingFrame& frame) {
    ++frames_;
    const auto now = frame.timestamp.time;
    frame_times_.push_back(now);
    for (const auto& [name, status] : frame.cameras) {
        auto it = cameras_.find(name);
        if (it == cameras_.end() || it->second != status) {
            const bool bad = status != CameraStatus::OK;
            if (it != cameras_.end() || bad) {
                bus_.publish({"camera_status", name, bad ? Severity::Warning : Severity::Info,
                              "camera " + name + ": " + std::string(toString(status)), frame.timestamp});
            }
            cameras_[name] = status;
        }
    }
    for (const auto& tool : frame.tools) {
        auto& summary = tools_[tool.name];
        const bool known = usable_times_.count(tool.name) > 0;
        auto& times = usable_times_[tool.name];
        if (!known || summary.status != tool.status) {
            const Severity sev = isUsable(tool.status) && tool.status != ToolStatus::DEGRADED ? Severity::Info
                                                                                              : Severity::Warning;
            bus_.publish({"tool_status", tool.name, sev,
                          "tool " + tool.name + ": " + std::string(toString(tool.status)), frame.timestamp});
        }
        summary.status = tool.status;
        summary.fre_mm = tool.fre_mm;
        summary.pose.reset();
        if (isUsable(tool.status) && tool.pose) {
            if (tool.pose->from() != tool.name || tool.pose->to() != frames::kTracker) {
                bus_.publish({"alarm", tool.name, Severity::Alarm,
                              "tool " + tool.name + ": pose is " + tool.pose->describe() + ", expected " + tool.name +
                                  "->" + frames::kTracker + "; not used",
                              frame.timestamp});
                summary.status = ToolStatus::BAD_FIT;
                continue;
            }
            summary.pose = tool.pose;
            last_usable_[tool.name] = now;
            times.push_back(now);
        }
    }
    prune(now);
}

void TrackingMonitor::prune(SteadyClock::time_point now) {
    const auto window = std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(window_s_));
    while (!frame_times_.empty() && now - frame_times_.front() >= window) frame_times_.pop_front();
    for (auto& [name, times] : usable_times_) {
        while (!times.empty() && now - times.front() >= window) times.pop_front();
    }
}

double TrackingMonitor::frameRateHz() const { return static_cast<double>(frame_times_.size()) / window_s_; }

std::map<std::string, ToolSummary> TrackingMonitor::tools(SteadyClock::time_point now) const {
    auto out = tools_;
    for (auto& [name, summary] : out) {
        auto it = usable_times_.find(name);
        summary.usable_rate_hz = it == usable_times_.end() ? 0.0 : static_cast<double>(it->second.size()) / window_s_;
        const auto last = last_usable_.find(name);
        if (isUsable(summary.status) && last != last_usable_.end() &&
            std::chrono::duration<double>(now - last->second).count() > stale_after_s_) {
            summary.status = ToolStatus::STALE;
            summary.pose.reset();
        }
    }
    return out;
}

}  // namespace trident::kernel
