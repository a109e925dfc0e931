#pragma once
// What reached the screen: 3D renders per second, and the latency from a frame's capture to the render that
// drew its pose being on screen (the status panel shows both; benchmarks read every sample).
#include <QElapsedTimer>
#include <deque>
#include <optional>
#include <utility>
#include <vector>

#include "trident/sdk/time.hpp"

namespace trident::gui {

class DisplayMeter {
public:
    DisplayMeter();
    // A render drew the pose of the frame captured at `capture`, `tracking_ms` after which the tracking thread had
    // processed it; nullopt: the render drew no live pose.
    void drawn(std::optional<std::pair<SteadyClock::time_point, double>> capture_and_tracking_ms);
    // The last render reached the screen.
    void presented();

    double fps() const;  // over the last second
    int frames() const { return frames_; }
    // The mean over the last second (-1: none), and every sample since the last clear.
    double latencyMs() const;
    const std::vector<double>& latencySamples() const { return latency_samples_; }
    const std::vector<double>& trackingLatencySamples() const { return tracking_latency_samples_; }
    void clearSamples();

private:
    QElapsedTimer clock_;
    int frames_ = 0;
    std::deque<qint64> render_times_;
    std::deque<std::pair<qint64, double>> screen_latency_;
    std::vector<double> latency_samples_, tracking_latency_samples_;
    // The frame whose pose the last render drew, until it is on screen.
    std::optional<std::pair<SteadyClock::time_point, double>> drawn_frame_;
};

}  // namespace trident::gui
