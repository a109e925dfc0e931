#include "display_meter.hpp"

#include <chrono>

namespace trident::gui {

DisplayMeter::DisplayMeter() { clock_.start(); }

void DisplayMeter::drawn(std::optional<std::pair<SteadyClock::time_point, double>> capture_and_tracking_ms) {
    drawn_frame_ = capture_and_tracking_ms;
}

void DisplayMeter::presented() {
    ++frames_;
    const qint64 now_ms = clock_.elapsed();
    render_times_.push_back(now_ms);
    while (!render_times_.empty() && now_ms - render_times_.front() > 1000) render_times_.pop_front();
    // Capture -> on screen, for renders that drew a live pose.
    if (drawn_frame_) {
        const double ms = std::chrono::duration<double, std::milli>(SteadyClock::now() - drawn_frame_->first).count();
        screen_latency_.emplace_back(now_ms, ms);
        if (latency_samples_.size() < 100000) {
            latency_samples_.push_back(ms);
            tracking_latency_samples_.push_back(drawn_frame_->second);
        }
        drawn_frame_.reset();
    }
    while (!screen_latency_.empty() && now_ms - screen_latency_.front().first > 1000) screen_latency_.pop_front();
}

double DisplayMeter::fps() const {
    const qint64 now = clock_.elapsed();
    int n = 0;
    for (auto t : render_times_) n += (now - t) <= 1000;
    return n;
}

double DisplayMeter::latencyMs() const {
    const qint64 now = clock_.elapsed();
    double sum = 0.0;
    int n = 0;
    for (const auto& [t, ms] : screen_latency_) {
        if (now - t > 1000) continue;  // nothing live drawn lately (e.g. the tracker is down): no figure
        sum += ms;
        ++n;
    }
    return n > 0 ? sum / n : -1.0;
}

void DisplayMeter::clearSamples() {
    latency_samples_.clear();
    tracking_latency_samples_.clear();
}

}  // namespace trident::gui
