#pragma once
// The tracking side of the clinical app, free of Qt: a view of the navigation engine
// (core/guidance/navigation_engine) over the site's session. The engine's thread pulls every frame at the
// tracker's full rate through the monitor, the navigator (while navigating, with the case's session log),
// and every sink of the site (OpenIGTLink streaming, PLUS recording); the display takes snapshots by
// timer without blocking it. A snapshot is dated when it is taken, so tool poses older than the
// staleness limit come out STALE and guidance over a stale frame comes out INVALID.
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "trident/kernel/session.hpp"
#include "trident/navigation/navigator.hpp"
#include "trident/navigation_engine/engine.hpp"

namespace trident::gui {

struct ToolState {
    std::string name;
    ToolStatus status = ToolStatus::MISSING;  // STALE when the last usable pose is too old
    double rate_hz = 0.0;                     // usable poses per second
    std::optional<RigidTransform> pose;       // "<tool>" -> "tracker" as the tracker made it; usable and fresh only
    std::optional<double> fre_mm;
    std::vector<std::string> cameras_used;
};

struct TrackingSnapshot {
    SteadyClock::time_point taken{};
    bool running = false;
    std::string error;                 // why the tracker gives no live data (open failure, disconnect, a stall)
    std::uint64_t frames = 0;          // frames seen since start
    double frame_rate_hz = 0.0;        // measured over the monitor's window
    double nominal_rate_hz = 0.0;
    double last_frame_age_ms = -1.0;   // -1: no frame yet
    double latency_ms = -1.0;          // frame timestamp -> processed, last frame
    SteadyClock::time_point frame_time{};  // capture time of the latest frame (display latency: to the render)
    std::uint64_t frame_index = 0;
    std::map<std::string, CameraStatus> cameras;
    std::vector<ToolState> tools;      // in the site's tool order (never a live pose while not running)
    // Latest guidance while navigating; INVALID with the engine's reason when the frame is too old now or
    // the tracker is down (navigation_engine::Snapshot::guidanceAt).
    std::optional<navigation::NavigationFrame> navigation;
    std::vector<navigation_engine::SinkState> sinks;  // the site's sinks (streaming, recording)

    const ToolState* tool(const std::string& name) const;
};

// A tool's usable poses, recorded by the thread: only poses with the frames "<tool>" -> "tracker" (the monitor's
// rule), and the instrument in the reference frame through the checked chain (navigation::instrumentToReference).
// The matrices are the inputs of pivot calibration and of the fiducial touches.
struct Recording {
    std::vector<Eigen::Isometry3d> instrument_poses;       // instrument tool -> tracker
    std::vector<Eigen::Isometry3d> instrument_in_reference;  // instrument tool -> frames::kReference (the template)
    std::uint64_t frames = 0;
    std::uint64_t frame_mismatches = 0;  // frames whose poses did not carry "<tool>" -> "tracker": not recorded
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
    // running and says why). The first start also opens the site's sinks, which stay open until the
    // service is destroyed. Restarting after a disconnect reopens the tracker.
    bool start();
    void stop();
    bool running() const { return engine_.running(); }
    std::string lastError() const;

    TrackingSnapshot snapshot() const;
    TrackingSnapshot snapshot(SteadyClock::time_point now) const;

    // Guidance from the next frame on (null: stop navigating). Drilled-path points are collected while set.
    // With `session_log`, every navigated frame is written there (`trident replay` reproduces it); throws
    // ConfigError when it cannot be created.
    void setNavigator(std::unique_ptr<navigation::Navigator> navigator, const std::filesystem::path& session_log = {});
    // The session log of the current (or, after setNavigator(nullptr), the last) navigation; empty if none.
    std::filesystem::path sessionLog() const;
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
    void onFrame(const TrackingFrame& frame, const navigation::NavigationFrame* nav);

    double stale_after_ms_;  // before session_: read from the site before the session takes it
    kernel::Session session_;
    std::string instrument_tool_ = "handpiece", reference_tool_ = "reference";
    std::string start_error_;  // why the last start() failed (the engine's snapshot says why it stopped)

    mutable std::mutex mutex_;  // what the engine's frame observer collects
    std::vector<Eigen::Vector3d> path_;
    bool recording_ = false;
    Recording recording_data_;
    std::filesystem::path session_log_;

    mutable std::mutex events_mutex_;
    std::deque<LoggedEvent> events_;
    std::uint64_t next_seq_ = 1;
    int subscription_ = 0;

    navigation_engine::NavigationEngine engine_;  // last: stopped before anything above goes
};

}  // namespace trident::gui
