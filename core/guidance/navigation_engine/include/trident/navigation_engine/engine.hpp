#pragma once
// The navigation engine: the one per-frame loop of Trident, shared by every front end (`trident run`,
// the clinical app). It runs a kernel Session's site on its own thread:
//
//   tracker.nextFrame  ->  TrackingMonitor.observe  ->  Navigator.update (while navigating a case)
//                      ->  every sink's consume     ->  one session-log line (while navigating)
//   then, once per pass, with or without a frame: TrackingMonitor.publishStale.
//
// Every call into a plugin (tracker start / nextFrame / stop / nominalRateHz / cameraStatistics, sink
// consume / statusLine / stop) is made inside a try while the plugin's library is loaded. A tracker that
// throws is an alarm on the bus and a stopped tracker (`tracker <call> failed: <what>`), never a crash; a
// sink that throws is dropped with an alarm (`sink '<plugin>' failed and was stopped: <what>`) and
// tracking goes on. Staleness has one rule and one wording: the monitor's for tools, and
// Snapshot::guidanceAt for guidance ("no new frame for N ms").
//
// The views never block the loop: after each frame (at most every `min_publish_interval`) and after
// each pass without one, the thread publishes an immutable Snapshot (a shared_ptr<const Snapshot> swapped
// under a short lock). A view evaluates a snapshot at the time it shows it (rates, STALE, guidance).
// A view that must see every frame (the app's pose recording) registers a FrameObserver, called on the
// engine thread.
//
// The engine does not own the Session: the Session must outlive it.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "trident/frame_io/recording_source.hpp"
#include "trident/kernel/events.hpp"
#include "trident/kernel/session.hpp"
#include "trident/kernel/tracking_monitor.hpp"
#include "trident/navigation/navigator.hpp"
#include "trident/navigation/session_log.hpp"

namespace trident::navigation_engine {

struct EngineOptions {
    // The site's safety.stale_after_ms: a tool pose or guidance older than this when shown is never live.
    double stale_after_ms = 100.0;
    double rate_window_s = 1.0;                       // the monitor's rate window
    // nextFrame's wait; also the stale check period. A running loop publishes at least this often, so a loop
    // that has not published for longer than the stale limit is stuck in a plugin call (Snapshot::stalledAt).
    std::chrono::milliseconds frame_timeout{50};
    // Snapshots are published after every frame, but not more often than this (very fast trackers).
    std::chrono::microseconds min_publish_interval{2000};
    // Sink status lines, camera statistics and recording statistics are refreshed at most this often.
    std::chrono::milliseconds status_interval{200};
    // stop() waits this long for a nextFrame in progress to return; a tracker that does not is left behind on
    // its own thread (still loaded, never touched again) and the engine stops without it. The tracker's own
    // stop() and destructor (a recorder finishing its files) are waited for, however long they take.
    std::chrono::milliseconds stop_timeout{1000};

    static EngineOptions forSite(const kernel::SiteConfig& site);
};

// A tracking sink of the site, as the loop sees it.
struct SinkState {
    std::string plugin;
    bool running = false;     // false: failed to open, or dropped after it threw
    std::string status_line;  // the sink's statusLine(), refreshed every status_interval
    std::string error;        // why it is not running
};

// What the engine reports about navigating a case: frames per guidance state and the session log.
struct NavigationSummary {
    std::filesystem::path session_log;  // empty when none was written
    std::map<navigation::GuidanceState, long> frames;
    long total() const;
};

// One published state of the engine. Immutable once published; copy it or hold the shared_ptr.
struct Snapshot {
    std::uint64_t sequence = 0;              // increases with every publication
    SteadyClock::time_point published{};
    bool running = false;                    // the tracker is open and the loop pulls its frames
    std::string tracker_error;               // why the tracker is not running (open, start, frame failure)
    bool tracker_failed = false;             // a tracker call threw since start() (exit code 1 of `trident run`)
    std::string tracker_plugin;
    double nominal_rate_hz = 0.0;
    SteadyClock::time_point started{};       // start() of the current run
    std::uint64_t processed = 0;             // frames processed since start()
    std::optional<TrackingFrame> frame;      // the latest frame
    SteadyClock::time_point frame_processed{};  // when the loop took it from the tracker
    // The monitor after the latest frame and stale check (never null): tools(now), frameRateHz(now),
    // cameras(), frames(). Only its const members can be reached; it publishes nothing.
    std::shared_ptr<const kernel::TrackingMonitor> monitor;
    bool navigating = false;
    std::optional<navigation::NavigationFrame> navigation;  // the latest guidance, as computed for its frame
    NavigationSummary navigation_summary;
    std::vector<SinkState> sinks;
    std::vector<CameraStatistics> camera_statistics;
    std::optional<frame_io::RecordingStats> recording;
    std::vector<kernel::Event> alarms;       // the engine's latest alarms (tracker, sinks, navigation), oldest first
    double stale_after_ms = 100.0;
    double frame_timeout_ms = 50.0;

    // A running loop that has not published for longer than the stale limit (and 1.5 frame timeouts) is stuck
    // in a plugin call (a tracker's nextFrame or statistics, a sink's consume): "tracker stalled: no answer
    // from the tracking loop for N ms". nullopt while the loop runs or when it is stopped.
    std::optional<std::string> stalledAt(SteadyClock::time_point now) const;
    // Why the tracker gives no live data at `now`: its error (tracker_error), the stall, or empty.
    std::string trackerProblemAt(SteadyClock::time_point now) const;
    // The guidance to show at `now`: nullopt when not navigating; INVALID with the reason when there is no
    // frame yet ("no frame yet"), the tracker is down ("tracker not running"), the loop is stalled
    // (stalledAt) or the latest frame is older than the stale limit ("no new frame for N ms"); else the
    // latest guidance. Never old numbers as live.
    std::optional<navigation::NavigationFrame> guidanceAt(SteadyClock::time_point now) const;
    // Frames processed per second of wall time between start() and `now`.
    double processedRateHz(SteadyClock::time_point now) const;
};

// What start() did: the tracker's open result, and the sinks opened by the first start().
struct StartResult {
    bool tracker_started = false;
    std::string error;        // the tracker's open or start failure
    bool bad_config = false;  // the tracker's failure was a configuration error (exit code 2)
    std::vector<kernel::SinkOpenResult> sink_failures;  // sinks that failed to open (first start only)
};

class NavigationEngine {
public:
    // Called on the engine thread for every frame, after the navigator (nav: null while not navigating).
    using FrameObserver = std::function<void(const TrackingFrame& frame, const navigation::NavigationFrame* nav)>;

    NavigationEngine(kernel::Session& session, EngineOptions options);
    explicit NavigationEngine(kernel::Session& session) : NavigationEngine(session, EngineOptions::forSite(session.site())) {}
    ~NavigationEngine();  // shutdown()
    NavigationEngine(const NavigationEngine&) = delete;
    NavigationEngine& operator=(const NavigationEngine&) = delete;

    // Opens the site's tracker (Session::openTracker: the frame source is attached to an image-level
    // tracker), starts it and starts the loop; the first call also opens the site's sinks, which stay
    // open across restarts. Calling it while running restarts the tracker (a reconnect). A tracker that
    // cannot be opened or started leaves the engine stopped, the reason in the result and the snapshot.
    StartResult start();
    // Stops the loop and the tracker (the sinks stay open for a later start()). Returns within stop_timeout
    // even when the tracker never returns from nextFrame: its thread is then left behind, with the alarm and
    // tracker_error `tracker did not return from nextFrame within N ms of stop; it was left behind`.
    void stop();
    // stop(), then stops every sink (a PLUS recorder finishes its file). The navigation stays set.
    void shutdown();

    // The latest snapshot (never null); it does not wait for the loop.
    std::shared_ptr<const Snapshot> snapshot() const;
    bool running() const { return snapshot()->running; }

    // Navigates from the next frame on with this navigator, writing every frame to a session log at
    // `session_log` when it is not empty (navigation/session_log.hpp; `trident replay` reproduces it).
    // Returns the summary of the navigation it replaces. Throws ConfigError when the log cannot be created.
    NavigationSummary setNavigation(std::unique_ptr<navigation::Navigator> navigator,
                                    const std::filesystem::path& session_log = {});
    // Ends the navigation (closes its session log) and returns its summary.
    NavigationSummary clearNavigation() { return setNavigation(nullptr); }
    bool navigating() const;

    void setFrameObserver(FrameObserver observer);

    kernel::Session& session() { return session_; }
    const EngineOptions& options() const { return options_; }

private:
    struct Navigation;
    struct Sink;
    struct Loop;
    void run(const std::shared_ptr<Loop>& loop, std::shared_ptr<TrackerDevice> tracker);
    void onFrame(const TrackingFrame& frame);
    // Sink status lines, recording statistics and (with a tracker) camera statistics; false when the
    // tracker threw.
    bool refreshStatus(TrackerDevice* tracker);
    void publish(bool running);
    void alarm(const std::string& source, const std::string& message);
    template <typename Call>
    bool guardedTracker(const char* what, Call&& call);
    bool trackerFailed(const char* what, const std::string& error);
    void feedSinks(const TrackingFrame& frame);
    void dropSink(Sink& sink, const std::string& error);

    kernel::Session& session_;
    EngineOptions options_;
    std::thread thread_;
    std::shared_ptr<Loop> loop_;  // shared with the loop's thread, which may outlive the engine (stop_timeout)
    std::atomic<bool> stop_{false};

    // Owned by the engine thread while it runs (by the caller of start() / stop() otherwise).
    std::unique_ptr<kernel::TrackingMonitor> monitor_;
    std::vector<std::unique_ptr<Sink>> sinks_;
    bool sinks_opened_ = false;
    std::string tracker_plugin_;  // the site's tracker plugin: the source of its alarms
    std::string tracker_error_;
    bool tracker_failed_ = false;
    double nominal_rate_hz_ = 0.0;
    SteadyClock::time_point started_{};
    std::uint64_t processed_ = 0;
    std::optional<TrackingFrame> last_frame_;
    SteadyClock::time_point last_processed_{};
    SteadyClock::time_point last_publish_{}, last_status_{};
    std::vector<CameraStatistics> camera_statistics_;
    std::optional<frame_io::RecordingStats> recording_;

    mutable std::mutex nav_mutex_;  // the navigation slot and the observer: swapped by views, used per frame
    std::unique_ptr<Navigation> navigation_;
    FrameObserver observer_;

    mutable std::mutex alarm_mutex_;
    std::vector<kernel::Event> alarms_;

    mutable std::mutex snapshot_mutex_;
    std::shared_ptr<const Snapshot> snapshot_;
    std::uint64_t sequence_ = 0;
    int subscription_ = 0;
};

// `<dir>/navigation-<UTC YYYYmmdd-HHMMSS>.jsonl`, with `-2`, `-3`, ... before the extension when that file
// exists already: the session log of a case navigated now.
std::filesystem::path newSessionLogPath(const std::filesystem::path& dir);

}  // namespace trident::navigation_engine
