#include "trident/navigation_engine/engine.hpp"

#include <algorithm>
#include <condition_variable>
#include <ctime>
#include <iomanip>
#include <sstream>

namespace trident::navigation_engine {

namespace {

constexpr std::size_t kMaxAlarms = 50;
constexpr const char* kNonStandard = "a non-standard exception";
constexpr const char* kNextFrame = "nextFrame";

double msBetween(SteadyClock::time_point a, SteadyClock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
}

navigation::NavigationFrame invalid(Timestamp t, std::string reason) {
    return navigation::NavigationFrame{t, navigation::GuidanceState::INVALID, std::move(reason), {}, {}};
}

// Runs a call into a plugin (or into code that a plugin's data reaches); the message of what it threw, or nullopt.
template <typename Call>
std::optional<std::string> callPlugin(Call&& call) {
    try {
        call();
        return std::nullopt;
    } catch (const std::exception& e) {
        return std::string(e.what());
    } catch (...) {
        return std::string(kNonStandard);
    }
}

}  // namespace

EngineOptions EngineOptions::forSite(const kernel::SiteConfig& site) {
    EngineOptions o;
    o.stale_after_ms = site.safety.stale_after_ms;
    // Half the stale limit (10 to 50 ms): a stall is told within the stale limit.
    o.frame_timeout = std::chrono::milliseconds(std::clamp(static_cast<int>(o.stale_after_ms / 2.0), 10, 50));
    return o;
}

long NavigationSummary::total() const {
    long n = 0;
    for (const auto& [state, count] : frames) n += count;
    return n;
}

std::optional<std::string> Snapshot::stalledAt(SteadyClock::time_point now) const {
    if (!running) return std::nullopt;
    const double silent_ms = msBetween(published, now);
    if (silent_ms <= std::max(stale_after_ms, 1.5 * frame_timeout_ms)) return std::nullopt;
    std::ostringstream why;
    why << "tracker stalled: no answer from the tracking loop for " << std::fixed << std::setprecision(0) << silent_ms
        << " ms";
    return why.str();
}

std::string Snapshot::trackerProblemAt(SteadyClock::time_point now) const {
    if (!tracker_error.empty()) return tracker_error;
    return stalledAt(now).value_or("");
}

std::optional<navigation::NavigationFrame> Snapshot::guidanceAt(SteadyClock::time_point now) const {
    if (!navigating) return std::nullopt;
    if (!navigation) return invalid({}, "no frame yet");
    if (!running) return invalid(navigation->timestamp, "tracker not running");
    if (auto stalled = stalledAt(now)) return invalid(navigation->timestamp, std::move(*stalled));
    const double age_ms = msBetween(navigation->timestamp.time, now);
    if (age_ms > stale_after_ms) {
        std::ostringstream why;
        why << "no new frame for " << std::fixed << std::setprecision(0) << age_ms << " ms";
        return invalid(navigation->timestamp, why.str());
    }
    return navigation;
}

double Snapshot::processedRateHz(SteadyClock::time_point now) const {
    const double s = std::chrono::duration<double>(now - started).count();
    return started != SteadyClock::time_point{} && s > 0 ? static_cast<double>(processed) / s : 0.0;
}

struct NavigationEngine::Navigation {
    std::unique_ptr<navigation::Navigator> navigator;
    std::unique_ptr<navigation::SessionLogWriter> log;
    std::optional<navigation::NavigationFrame> last;
    NavigationSummary summary;
};

// The loop thread's link to the engine. The thread holds `mutex` while it works on the engine and releases it
// around each tracker call; stop() takes it to leave a thread stuck in a call behind (`left_behind`), after which
// the thread touches only this block and its tracker.
struct NavigationEngine::Loop {
    std::mutex mutex;
    std::condition_variable finished_cv;
    bool finished = false;
    bool left_behind = false;
    const char* in_call = nullptr;  // the tracker call in progress
};

struct NavigationEngine::Sink {
    std::string plugin;
    std::shared_ptr<TrackingSink> sink;  // null once failed or dropped
    std::string status_line;
    std::string error;
};

NavigationEngine::NavigationEngine(kernel::Session& session, EngineOptions options)
    : session_(session), options_(options) {
    monitor_ = std::make_unique<kernel::TrackingMonitor>(session_.events(), options_.rate_window_s,
                                                         options_.stale_after_ms / 1000.0);
    if (session_.site().tracker) tracker_plugin_ = session_.site().tracker->plugin;
    subscription_ = session_.events().subscribe([this](const kernel::Event& e) {
        if (e.severity != kernel::Severity::Alarm) return;
        std::lock_guard lock(alarm_mutex_);
        alarms_.push_back(e);
        if (alarms_.size() > kMaxAlarms) alarms_.erase(alarms_.begin());
    });
    publish(false);
}

NavigationEngine::~NavigationEngine() {
    shutdown();
    session_.events().unsubscribe(subscription_);
}

void NavigationEngine::alarm(const std::string& source, const std::string& message) {
    session_.events().publish({"alarm", source, kernel::Severity::Alarm, message, now()});
}

bool NavigationEngine::trackerFailed(const char* what, const std::string& error) {
    tracker_error_ = std::string("tracker ") + what + " failed" +
                     (error == kNonStandard ? std::string(" with ") + kNonStandard : ": " + error);
    tracker_failed_ = true;
    alarm(tracker_plugin_.empty() ? "tracker" : tracker_plugin_, tracker_error_);
    return false;
}

// Every call into the tracker plugin is guarded, while its library is loaded: an exception object whose type
// lives in the plugin must not outlive the session.
template <typename Call>
bool NavigationEngine::guardedTracker(const char* what, Call&& call) {
    const auto error = callPlugin(std::forward<Call>(call));
    return !error || trackerFailed(what, *error);
}

StartResult NavigationEngine::start() {
    stop();
    StartResult result;
    tracker_error_.clear();
    tracker_failed_ = false;
    auto opened = session_.openTracker();
    std::shared_ptr<TrackerDevice> tracker = std::move(opened.tracker);
    if (!tracker) {
        tracker_error_ = opened.error;
        result.error = opened.error;
        result.bad_config = opened.bad_config;
    } else if (!guardedTracker("start", [&] { tracker->start(); })) {
        result.error = tracker_error_;
        tracker.reset();
    } else if (!guardedTracker("rate", [&] { nominal_rate_hz_ = tracker->nominalRateHz(); })) {
        guardedTracker("stop", [&] { tracker->stop(); });
        result.error = tracker_error_;
        tracker.reset();
    }
    if (!sinks_opened_) {
        sinks_opened_ = true;
        for (auto& r : session_.openSinks()) {
            if (!r.sink) result.sink_failures.push_back(r);
            sinks_.push_back(std::make_unique<Sink>(Sink{r.plugin, std::move(r.sink), {}, r.error}));
        }
    }
    monitor_ = std::make_unique<kernel::TrackingMonitor>(session_.events(), options_.rate_window_s,
                                                         options_.stale_after_ms / 1000.0);
    last_frame_.reset();
    processed_ = 0;
    started_ = SteadyClock::now();
    camera_statistics_.clear();
    {
        std::lock_guard lock(nav_mutex_);
        if (navigation_) navigation_->last.reset();
    }
    result.tracker_started = tracker != nullptr;
    if (!tracker) {
        nominal_rate_hz_ = 0.0;
        refreshStatus(nullptr);
        publish(false);
        return result;
    }
    refreshStatus(nullptr);  // the camera statistics come with the loop's first status refresh
    publish(true);
    stop_ = false;
    loop_ = std::make_shared<Loop>();
    thread_ = std::thread([this, loop = loop_, tracker = std::move(tracker)]() mutable { run(loop, std::move(tracker)); });
    return result;
}

void NavigationEngine::stop() {
    stop_ = true;
    if (!thread_.joinable()) return;
    std::unique_lock lock(loop_->mutex);
    const auto finished = [&] { return loop_->finished; };
    // A frame is due within frame_timeout: a nextFrame that has not returned by stop_timeout never will. The
    // device's own stop and destructor (a recorder finishing its files) are waited for, however long.
    const bool stuck = !loop_->finished_cv.wait_for(lock, options_.stop_timeout, finished) && loop_->in_call == kNextFrame;
    if (!stuck) {
        loop_->finished_cv.wait(lock, finished);
        lock.unlock();
        thread_.join();
    } else {
        // The tracker is inside a call that does not return: its thread is left behind and never touches the
        // engine again (it stops and destroys the tracker if the call ever returns).
        loop_->left_behind = true;
        lock.unlock();
        thread_.detach();
        tracker_error_ = std::string("tracker did not return from ") + kNextFrame + " within " +
                         std::to_string(options_.stop_timeout.count()) + " ms of stop; it was left behind";
        tracker_failed_ = true;
        alarm(tracker_plugin_.empty() ? "tracker" : tracker_plugin_, tracker_error_);
    }
    loop_.reset();
    refreshStatus(nullptr);
    publish(false);
}

void NavigationEngine::shutdown() {
    stop();
    for (auto& s : sinks_) {
        if (!s->sink) continue;
        if (const auto error = callPlugin([&] { s->sink->stop(); })) {
            alarm(s->plugin, "sink '" + s->plugin + "' failed to stop: " + *error);
        }
        s->sink.reset();
        s->error = "stopped";
    }
    publish(false);
}

void NavigationEngine::run(const std::shared_ptr<Loop>& loop, std::shared_ptr<TrackerDevice> tracker) {
    const auto frame_timeout = options_.frame_timeout;
    std::unique_lock lock(loop->mutex);
    // A tracker call, made with the engine unlocked (stop() may leave this thread behind meanwhile).
    const auto unlocked = [&](const char* what, auto&& call) {
        loop->in_call = what;
        lock.unlock();
        auto error = callPlugin(call);
        lock.lock();
        loop->in_call = nullptr;
        return error;
    };
    bool ok = true;
    while (ok && !stop_) {
        std::optional<TrackingFrame> frame;
        const auto error = unlocked(kNextFrame, [&] { frame = tracker->nextFrame(frame_timeout); });
        if (loop->left_behind) break;
        ok = !error || trackerFailed("frame", *error);
        if (ok && frame) onFrame(*frame);
        const auto now = SteadyClock::now();
        // The one stale check of a pass, with or without a frame.
        monitor_->publishStale(now);
        if (ok && now - last_status_ >= options_.status_interval) ok = refreshStatus(tracker.get());
        if (ok && (!frame || now - last_publish_ >= options_.min_publish_interval)) publish(true);
    }
    // Stopped, failed (the device is stopped the same way) or left behind.
    const auto stop_error = unlocked("stop", [&] { tracker->stop(); });
    unlocked("its destructor", [&] { tracker.reset(); });
    if (!loop->left_behind) {
        if (stop_error) trackerFailed("stop", *stop_error);
        if (!ok) {
            // The device failed: say so in the snapshot.
            camera_statistics_.clear();
            publish(false);
        }
    }
    loop->finished = true;
    loop->finished_cv.notify_all();
}

void NavigationEngine::onFrame(const TrackingFrame& frame) {
    last_processed_ = SteadyClock::now();
    monitor_->observe(frame);
    ++processed_;
    std::lock_guard lock(nav_mutex_);
    const navigation::NavigationFrame* nav = nullptr;
    double age_ms = 0.0;
    if (navigation_) {
        auto& n = *navigation_;
        const auto shown = SteadyClock::now();
        if (const auto error = callPlugin([&] { n.last = n.navigator->update(frame, shown); })) {
            n.last = invalid(frame.timestamp, "navigation failed: " + *error);
            alarm("navigation", "navigation failed: " + *error);
        }
        age_ms = msBetween(frame.timestamp.time, shown);
        ++n.summary.frames[n.last->state];
        nav = &*n.last;
    }
    feedSinks(frame);
    if (navigation_ && navigation_->log) {
        auto& n = *navigation_;
        if (const auto error = callPlugin([&] { n.log->writeFrame(frame, *n.last, age_ms); })) {
            alarm("navigation", "session log " + n.summary.session_log.string() + " failed and was closed: " + *error);
            n.log.reset();
        }
    }
    if (observer_) observer_(frame, nav);
    last_frame_ = frame;
}

// A sink that throws is dropped with an alarm; tracking and the other sinks go on.
void NavigationEngine::dropSink(Sink& s, const std::string& error) {
    s.error = error;
    s.sink.reset();
    alarm(s.plugin, "sink '" + s.plugin + "' failed and was stopped: " + error);
}

void NavigationEngine::feedSinks(const TrackingFrame& frame) {
    for (auto& s : sinks_) {
        if (!s->sink) continue;
        if (const auto error = callPlugin([&] { s->sink->consume(frame); })) dropSink(*s, *error);
    }
}

bool NavigationEngine::refreshStatus(TrackerDevice* tracker) {
    last_status_ = SteadyClock::now();
    for (auto& s : sinks_) {
        if (!s->sink) continue;
        std::string line;
        if (const auto error = callPlugin([&] { line = s->sink->statusLine(); })) {
            dropSink(*s, *error);
        } else {
            s->status_line = std::move(line);
        }
    }
    recording_ = session_.recordingStats();
    if (!tracker) return true;
    std::vector<CameraStatistics> stats;
    const auto statistics = [&] {
        if (auto* image_tracker = tracker->imageTracker()) stats = image_tracker->cameraStatistics();
    };
    if (!guardedTracker("statistics", statistics)) return false;
    camera_statistics_ = std::move(stats);
    return true;
}

void NavigationEngine::publish(bool running) {
    auto s = std::make_shared<Snapshot>();
    s->published = SteadyClock::now();
    last_publish_ = s->published;
    s->running = running;
    s->tracker_error = tracker_error_;
    s->tracker_failed = tracker_failed_;
    s->tracker_plugin = tracker_plugin_;
    s->nominal_rate_hz = nominal_rate_hz_;
    s->started = started_;
    s->processed = processed_;
    s->frame = last_frame_;
    s->frame_processed = last_processed_;
    s->monitor = std::make_shared<const kernel::TrackingMonitor>(*monitor_);
    s->stale_after_ms = options_.stale_after_ms;
    s->frame_timeout_ms = std::chrono::duration<double, std::milli>(options_.frame_timeout).count();
    for (const auto& k : sinks_) s->sinks.push_back({k->plugin, k->sink != nullptr, k->status_line, k->error});
    s->camera_statistics = camera_statistics_;
    s->recording = recording_;
    {
        std::lock_guard lock(nav_mutex_);
        if (navigation_) {
            s->navigating = true;
            s->navigation = navigation_->last;
            s->navigation_summary = navigation_->summary;
        }
    }
    {
        std::lock_guard lock(alarm_mutex_);
        s->alarms = alarms_;
    }
    std::lock_guard lock(snapshot_mutex_);
    s->sequence = ++sequence_;
    snapshot_ = std::move(s);
}

std::shared_ptr<const Snapshot> NavigationEngine::snapshot() const {
    std::lock_guard lock(snapshot_mutex_);
    return snapshot_;
}

NavigationSummary NavigationEngine::setNavigation(std::unique_ptr<navigation::Navigator> navigator,
                                                  const std::filesystem::path& session_log) {
    std::unique_ptr<Navigation> next;
    if (navigator) {
        next = std::make_unique<Navigation>();
        if (!session_log.empty()) {
            next->log = std::make_unique<navigation::SessionLogWriter>(session_log, *navigator);
            next->summary.session_log = session_log;
        }
        next->navigator = std::move(navigator);
    }
    std::unique_ptr<Navigation> previous;
    {
        std::lock_guard lock(nav_mutex_);
        previous = std::move(navigation_);
        navigation_ = std::move(next);
    }
    return previous ? previous->summary : NavigationSummary{};
}

bool NavigationEngine::navigating() const {
    std::lock_guard lock(nav_mutex_);
    return navigation_ != nullptr;
}

void NavigationEngine::setFrameObserver(FrameObserver observer) {
    std::lock_guard lock(nav_mutex_);
    observer_ = std::move(observer);
}

std::filesystem::path newSessionLogPath(const std::filesystem::path& dir) {
    char stamp[32];
    const std::time_t wall = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&wall, &utc);
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &utc);
    const std::string base = std::string("navigation-") + stamp;
    auto path = dir / (base + ".jsonl");
    for (int k = 2; std::filesystem::exists(path); ++k) path = dir / (base + "-" + std::to_string(k) + ".jsonl");
    return path;
}

}  // namespace trident::navigation_engine
