#include "trident/gui/tracking_service.hpp"

#include <spdlog/spdlog.h>

#include "trident/sdk/errors.hpp"

namespace trident::gui {

namespace {

constexpr std::size_t kMaxEvents = 500;
constexpr std::size_t kMaxPathPoints = 20000;
constexpr std::size_t kMaxRecorded = 20000;

double msBetween(SteadyClock::time_point a, SteadyClock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
}

const ToolPose* usablePose(const TrackingFrame& f, const std::string& name) {
    for (const auto& t : f.tools) {
        if (t.name == name && t.pose && isUsable(t.status)) return &t;
    }
    return nullptr;
}

// A pose in the frames a tracker reports: "<tool>" -> "tracker" (kernel::TrackingMonitor's rule).
bool trackerFrames(const ToolPose& t) { return t.pose->from() == t.name && t.pose->to() == frames::kTracker; }

navigation_engine::EngineOptions engineOptions(const kernel::SiteConfig& site) {
    auto o = navigation_engine::EngineOptions::forSite(site);
    o.frame_timeout = std::chrono::milliseconds(50);  // a stop or reconnect waits at most this
    return o;
}

}  // namespace

const ToolState* TrackingSnapshot::tool(const std::string& name) const {
    for (const auto& t : tools) {
        if (t.name == name) return &t;
    }
    return nullptr;
}

TrackingService::TrackingService(kernel::SiteConfig site)
    : stale_after_ms_(site.safety.stale_after_ms), session_(std::move(site)), engine_(session_, engineOptions(session_.site())) {
    subscription_ = session_.events().subscribe([this](const kernel::Event& e) {
        std::lock_guard lock(events_mutex_);
        events_.push_back({next_seq_++, e});
        while (events_.size() > kMaxEvents) events_.pop_front();
    });
    // The instrument is the tool called "handpiece", else the first tool with a tip; the reference is the
    // tool called "reference", else the first other tool.
    const auto& tools = session_.site().tools;
    bool have_hp = false, have_ref = false;
    for (const auto& t : tools) {
        have_hp = have_hp || t.name == "handpiece";
        have_ref = have_ref || t.name == "reference";
    }
    if (!have_hp) {
        for (const auto& t : tools) {
            if (t.tip) {
                instrument_tool_ = t.name;
                break;
            }
        }
    }
    if (!have_ref) {
        for (const auto& t : tools) {
            if (t.name != instrument_tool_) {
                reference_tool_ = t.name;
                break;
            }
        }
    }
    session_.announcePlugins();
    engine_.setFrameObserver([this](const TrackingFrame& f, const navigation::NavigationFrame* nav) { onFrame(f, nav); });
}

TrackingService::~TrackingService() {
    stop();
    session_.events().unsubscribe(subscription_);
}

bool TrackingService::start() {
    const auto r = engine_.start();
    start_error_ = r.error;
    return r.tracker_started;
}

void TrackingService::stop() { engine_.stop(); }

std::string TrackingService::lastError() const {
    const auto snap = engine_.snapshot();
    return snap->tracker_error.empty() ? start_error_ : snap->tracker_error;
}

// On the engine thread, for every frame: the drilled path while navigating, the instrument's poses while
// recording.
void TrackingService::onFrame(const TrackingFrame& frame, const navigation::NavigationFrame* nav) {
    std::lock_guard lock(mutex_);
    if (nav && nav->state != navigation::GuidanceState::INVALID && nav->guidance && path_.size() < kMaxPathPoints) {
        const auto& g = *nav->guidance;
        if (g.depth_mm >= -0.25 && g.lateral_mm <= 3.0) path_.push_back(g.tip_mm);
    }
    if (recording_ && recording_data_.instrument_poses.size() < kMaxRecorded) {
        ++recording_data_.frames;
        const auto* hp = usablePose(frame, instrument_tool_);
        if (hp && !trackerFrames(*hp)) {
            ++recording_data_.frame_mismatches;  // the monitor raises the alarm
        } else if (hp) {
            recording_data_.instrument_poses.push_back(hp->pose->matrix());
            if (const auto* ref = usablePose(frame, reference_tool_)) {
                try {
                    recording_data_.instrument_in_reference.push_back(
                        navigation::instrumentToReference(*ref->pose, *hp->pose, reference_tool_).matrix());
                } catch (const FrameMismatchError&) {
                    ++recording_data_.frame_mismatches;
                }
            }
        }
    }
}

TrackingSnapshot TrackingService::snapshot() const { return snapshot(SteadyClock::now()); }

TrackingSnapshot TrackingService::snapshot(SteadyClock::time_point at) const {
    const auto e = engine_.snapshot();
    TrackingSnapshot s;
    s.taken = at;
    s.running = e->running;
    s.error = e->tracker_error.empty() && !e->running ? start_error_ : e->trackerProblemAt(at);
    s.nominal_rate_hz = e->nominal_rate_hz;
    s.sinks = e->sinks;
    const auto& monitor = *e->monitor;
    s.frames = monitor.frames();
    s.frame_rate_hz = s.running ? monitor.frameRateHz(at) : 0.0;
    s.cameras = monitor.cameras();
    const auto& last = e->frame;
    if (last) {
        s.last_frame_age_ms = msBetween(last->timestamp.time, at);
        s.latency_ms = msBetween(last->timestamp.time, e->frame_processed);
        s.frame_time = last->timestamp.time;
        s.frame_index = last->timestamp.frame_index;
    }
    const auto summaries = monitor.tools(at);
    for (const auto& def : session_.site().tools) {
        ToolState t;
        t.name = def.name;
        if (const auto it = summaries.find(def.name); it != summaries.end()) {
            t.status = it->second.status;
            t.rate_hz = s.running ? it->second.usable_rate_hz : 0.0;
            // A tracker that stopped (disconnect) leaves its last poses: they are stale, not live.
            if (!s.running && isUsable(t.status)) t.status = ToolStatus::STALE;
            if (it->second.pose && isUsable(t.status)) t.pose = it->second.pose;
            t.fre_mm = it->second.fre_mm;
        }
        if (last && s.running) {
            for (const auto& p : last->tools) {
                if (p.name == def.name) t.cameras_used = p.cameras_used;
            }
        }
        s.tools.push_back(std::move(t));
    }
    // A camera the tracker stopped reporting is MISSING, and so is every camera when the tracker is down.
    if (!s.running) {
        for (auto& [name, status] : s.cameras) status = CameraStatus::MISSING;
    }
    // No guidance before the navigator's first frame; after it, the engine's one stale rule.
    if (e->navigation) s.navigation = e->guidanceAt(at);
    return s;
}

void TrackingService::setNavigator(std::unique_ptr<navigation::Navigator> navigator,
                                   const std::filesystem::path& session_log) {
    const bool navigating = navigator != nullptr;
    engine_.setNavigation(std::move(navigator), session_log);
    if (navigating) {
        std::lock_guard lock(mutex_);
        session_log_ = session_log;
    }
}

bool TrackingService::navigating() const { return engine_.navigating(); }

std::filesystem::path TrackingService::sessionLog() const {
    std::lock_guard lock(mutex_);
    return session_log_;
}

std::vector<Eigen::Vector3d> TrackingService::drilledPath() const {
    std::lock_guard lock(mutex_);
    return path_;
}

void TrackingService::clearDrilledPath() {
    std::lock_guard lock(mutex_);
    path_.clear();
}

void TrackingService::startRecording() {
    std::lock_guard lock(mutex_);
    recording_data_ = {};
    recording_ = true;
}

Recording TrackingService::recording() const {
    std::lock_guard lock(mutex_);
    return recording_data_;
}

Recording TrackingService::stopRecording() {
    std::lock_guard lock(mutex_);
    recording_ = false;
    return std::move(recording_data_);
}

std::vector<TrackingService::LoggedEvent> TrackingService::eventsSince(std::uint64_t seq) const {
    std::lock_guard lock(events_mutex_);
    std::vector<LoggedEvent> out;
    for (const auto& e : events_) {
        if (e.seq > seq) out.push_back(e);
    }
    return out;
}

double TrackingService::processedRateHz() const { return engine_.snapshot()->processedRateHz(SteadyClock::now()); }

}  // namespace trident::gui
