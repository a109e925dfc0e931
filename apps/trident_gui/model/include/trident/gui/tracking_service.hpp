#pragma once
// The tracking side of the clinical app, free of Qt: the site's session and tracker, a thread that pulls
// every frame at the tracker's full rate through the TrackingMonitor and (while navigating) the
// Navigator, and snapshots the display takes by timer. The display never blocks the thread: it only
// copies the latest state under a short lock. A snapshot is dated when it is taken, so tool poses
// older than the staleness limit come out STALE and guidance over a stale frame comes out INVALID.
#include <Eigen/Geometry>
#include <atomic>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "trident/kernel/session.hpp"
#include "trident/kernel/tracking_monitor.hpp"
#include "trident/navigation/navigator.hpp"

namespace trident::gui {

struct ToolState {
    std::string name;
    ToolStatus status = ToolStatus::MISSING;  // STALE when the last usable pose is too old
    double rate_hz = 0.0;                     // usable poses per second
    std::optional<Eigen::Isometry3d> pose;    // tool -> tracker, only while usable and fresh
    std::optional<double> fre_mm;
    std::vector<std::string> cameras_used;
};

struct TrackingSnapshot {
    SteadyClock::time_point taken{};
    bool running = false;
    std::string error;                 // why the tracker is not running (open failure, disconnect)
    std::uint64_t frames = 0;          // frames seen since start
    double frame_rate_hz = 0.0;        // measured over the monitor's window
    double nominal_rate_hz = 0.0;
    double last_frame_age_ms = -1.0;   // -1: no frame yet
    double latency_ms = -1.0;          // frame timestamp -> processed, last frame
    SteadyClock::time_point frame_time{};  // capture time of the latest frame (display latency: to the render)
    std::uint64_t frame_index = 0;
    std::map<std::string, CameraStatus> cameras;
    std::vector<ToolState> tools;      // in the site's tool order (never a live pose while not running)
    // Latest guidance while navigating; INVALID with reason "stale" when the frame is too old now.
    std::optional<navigation::NavigationFrame> navigation;

    const ToolState* tool(const std::string& name) const;
};

// A tool's usable poses and the tip positions the navigator computed, recorded by the thread.
struct Recording {
    std::vector<Eigen::Isometry3d> instrument_poses;       // instrument tool -> tracker
    std::vector<Eigen::Isometry3d> instrument_in_reference;  // instrument tool -> reference template
    std::uint64_t frames = 0;
};

class TrackingService {
public:
    // Scans the plugins with the site's policy (refusals are published on the bus, see events()). A pose
    // older than the site's safety.stale_after_ms is never shown as live.
    explicit TrackingService(kernel::SiteConfig site);
    double staleAfterMs() const { return stale_after_ms_; }
    ~TrackingService();
    TrackingService(const TrackingService&) = delete;
    TrackingService& operator=(const TrackingService&) = delete;

    kernel::Session& session() { return session_; }
    const kernel::SiteConfig& site() const { return session_.site(); }
    std::string instrumentTool() const { return instrument_tool_; }
    std::string referenceTool() const { return reference_tool_; }

    // Opens the site's tracker and starts the thread; false with lastError() on failure (the app keeps
    // running and says why). Restarting after a disconnect reopens the tracker.
    bool start();
    void stop();
    bool running() const { return running_.load(); }
    std::string lastError() const;

    TrackingSnapshot snapshot() const;
    TrackingSnapshot snapshot(SteadyClock::time_point now) const;

    // Guidance from the next frame on (null: stop navigating). Drilled-path points are collected while set.
    void setNavigator(std::unique_ptr<navigation::Navigator> navigator);
    bool navigating() const;
    // Tip positions (image frame) while the tip was at or past the planned entry (depth >= -0.25 mm) and
    // within 3 mm of the planned axis, with valid or degraded guidance: the drilled path.
    std::vector<Eigen::Vector3d> drilledPath() const;
    void clearDrilledPath();

    // Records the instrument's usable poses (with the reference visible for instrument_in_reference).
    void startRecording();
    Recording recording() const;  // what was recorded so far (copy)
    Recording stopRecording();

    // Events of the bus (plugins, tool and camera status changes, alarms) with a sequence number.
    struct LoggedEvent {
        std::uint64_t seq = 0;
        kernel::Event event;
    };
    std::vector<LoggedEvent> eventsSince(std::uint64_t seq) const;

    // Frames processed per second of wall time since start() (benchmarks).
    double processedRateHz() const;

private:
    void run(std::shared_ptr<TrackerDevice> tracker);

    double stale_after_ms_;  // before session_: read from the site before the session takes it
    kernel::Session session_;
    std::string instrument_tool_ = "handpiece", reference_tool_ = "reference";
    std::unique_ptr<kernel::TrackingMonitor> monitor_;
    std::thread thread_;
    std::atomic<bool> running_{false}, stop_{false};

    mutable std::mutex mutex_;  // everything below
    std::string error_;
    double nominal_rate_hz_ = 0.0;
    std::optional<TrackingFrame> last_frame_;
    SteadyClock::time_point last_processed_{};
    SteadyClock::time_point started_{};
    std::uint64_t processed_ = 0;
    std::unique_ptr<navigation::Navigator> navigator_;
    std::optional<navigation::NavigationFrame> nav_frame_;
    std::vector<Eigen::Vector3d> path_;
    bool recording_ = false;
    Recording recording_data_;

    mutable std::mutex events_mutex_;
    std::deque<LoggedEvent> events_;
    std::uint64_t next_seq_ = 1;
    int subscription_ = 0;
};

}  // namespace trident::gui
