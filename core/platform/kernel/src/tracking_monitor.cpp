#include "trident/kernel/tracking_monitor.hpp"

#include <algorithm>
#include <iomanip>
#include <sstream>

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
        // A tool announced STALE announces its status again with its next frame.
        const bool was_stale = stale_published_.erase(tool.name) > 0;
        if (!known || was_stale || summary.status != tool.status) {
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

double TrackingMonitor::rateHz(const std::deque<SteadyClock::time_point>& times, SteadyClock::time_point now) const {
    const auto window = std::chrono::duration<double>(window_s_);
    const auto in_window =
        std::count_if(times.begin(), times.end(), [&](SteadyClock::time_point t) { return t <= now && now - t < window; });
    return static_cast<double>(in_window) / window_s_;
}

double TrackingMonitor::frameRateHz(SteadyClock::time_point now) const { return rateHz(frame_times_, now); }

bool TrackingMonitor::isStale(const std::string& tool, SteadyClock::time_point now) const {
    const auto last = last_usable_.find(tool);
    return last != last_usable_.end() && std::chrono::duration<double>(now - last->second).count() > stale_after_s_;
}

void TrackingMonitor::publishStale(SteadyClock::time_point now) {
    for (const auto& [name, summary] : tools_) {
        if (!isUsable(summary.status) || !isStale(name, now) || stale_published_.count(name) > 0) continue;
        const double age_ms = std::chrono::duration<double, std::milli>(now - last_usable_.at(name)).count();
        std::ostringstream message;
        message << "tool " << name << ": " << toString(ToolStatus::STALE) << " (no usable pose for " << std::fixed
                << std::setprecision(0) << age_ms << " ms)";
        bus_.publish({"tool_status", name, Severity::Warning, message.str(), Timestamp{now, 0}});
        stale_published_.insert(name);
    }
}

std::map<std::string, ToolSummary> TrackingMonitor::tools(SteadyClock::time_point now) const {
    auto out = tools_;
    for (auto& [name, summary] : out) {
        auto it = usable_times_.find(name);
        summary.usable_rate_hz = it == usable_times_.end() ? 0.0 : rateHz(it->second, now);
        if (isUsable(summary.status) && isStale(name, now)) {
            summary.status = ToolStatus::STALE;
            summary.pose.reset();
        }
    }
    return out;
}

}  // namespace trident::kernel
