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

}  // namespace

const ToolState* TrackingSnapshot::tool(const std::string& name) const {
    for (const auto& t : tools) {
        if (t.name == name) return &t;
    }
    return nullptr;
}

TrackingService::TrackingService(kernel::SiteConfig site)
    : stale_after_ms_(site.safety.stale_after_ms), session_(std::move(site)) {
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
}

TrackingService::~TrackingService() {
    stop();
    session_.events().unsubscribe(subscription_);
}

bool TrackingService::start() {
    stop();
    auto opened = session_.openTracker();
    if (!opened.tracker) {
        std::lock_guard lock(mutex_);
        error_ = opened.error;
        return false;
    }
    try {
        opened.tracker->start();
    } catch (const std::exception& e) {
        std::lock_guard lock(mutex_);
        error_ = "tracker '" + session_.site().tracker->plugin + "' failed to start: " + e.what();
        session_.events().publish({"alarm", "tracker", kernel::Severity::Alarm, error_, now()});
        return false;
    }
    {
        std::lock_guard lock(mutex_);
        error_.clear();
        nominal_rate_hz_ = opened.tracker->nominalRateHz();
        monitor_ = std::make_unique<kernel::TrackingMonitor>(session_.events(), 1.0, stale_after_ms_ / 1000.0);
        last_frame_.reset();
        nav_frame_.reset();
        processed_ = 0;
        started_ = SteadyClock::now();
    }
    stop_ = false;
    running_ = true;
    thread_ = std::thread([this, tracker = std::move(opened.tracker)]() mutable { run(std::move(tracker)); });
    return true;
}

void TrackingService::stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    running_ = false;
}

std::string TrackingService::lastError() const {
    std::lock_guard lock(mutex_);
    return error_;
}

void TrackingService::run(std::shared_ptr<TrackerDevice> tracker) {
    std::string failure;
    while (!stop_) {
        std::optional<TrackingFrame> frame;
        try {
            frame = tracker->nextFrame(std::chrono::milliseconds(50));
        } catch (const std::exception& e) {
            failure = std::string("tracker disconnected: ") + e.what();
            break;
        }
        if (!frame) {
            std::lock_guard lock(mutex_);
            monitor_->publishStale(SteadyClock::now());
            continue;
        }
        const auto processed = SteadyClock::now();
        std::lock_guard lock(mutex_);
        monitor_->observe(*frame);
        if (navigator_) {
            nav_frame_ = navigator_->update(*frame, processed);
            if (nav_frame_->state != navigation::GuidanceState::INVALID && nav_frame_->guidance &&
                path_.size() < kMaxPathPoints) {
                const auto& g = *nav_frame_->guidance;
                if (g.depth_mm >= -0.25 && g.lateral_mm <= 3.0) path_.push_back(g.tip_mm);
            }
        }
        if (recording_ && recording_data_.instrument_poses.size() < kMaxRecorded) {
            ++recording_data_.frames;
            if (const auto* hp = usablePose(*frame, instrument_tool_)) {
                recording_data_.instrument_poses.push_back(hp->pose->matrix());
                if (const auto* ref = usablePose(*frame, reference_tool_)) {
                    recording_data_.instrument_in_reference.push_back(
                        Eigen::Isometry3d(ref->pose->matrix().inverse() * hp->pose->matrix()));
                }
            }
        }
        last_frame_ = std::move(frame);
        last_processed_ = processed;
        ++processed_;
    }
    try {
        tracker->stop();
    } catch (const std::exception& e) {
        spdlog::warn("tracker stop failed: {}", e.what());
    }
    if (!failure.empty()) {
        {
            std::lock_guard lock(mutex_);
            error_ = failure;
        }
        session_.events().publish({"alarm", "tracker", kernel::Severity::Alarm, failure, now()});
    }
    running_ = false;
}

TrackingSnapshot TrackingService::snapshot() const { return snapshot(SteadyClock::now()); }

TrackingSnapshot TrackingService::snapshot(SteadyClock::time_point at) const {
    TrackingSnapshot s;
    s.taken = at;
    s.running = running_.load();
    std::lock_guard lock(mutex_);
    s.error = error_;
    s.nominal_rate_hz = nominal_rate_hz_;
    if (!monitor_) return s;
    s.frames = monitor_->frames();
    s.frame_rate_hz = s.running ? monitor_->frameRateHz(at) : 0.0;
    s.cameras = monitor_->cameras();
    if (last_frame_) {
        s.last_frame_age_ms = msBetween(last_frame_->timestamp.time, at);
        s.latency_ms = msBetween(last_frame_->timestamp.time, last_processed_);
        s.frame_time = last_frame_->timestamp.time;
        s.frame_index = last_frame_->timestamp.frame_index;
    }
    const auto summaries = monitor_->tools(at);
    for (const auto& def : session_.site().tools) {
        ToolState t;
        t.name = def.name;
        if (const auto it = summaries.find(def.name); it != summaries.end()) {
            t.status = it->second.status;
            t.rate_hz = s.running ? it->second.usable_rate_hz : 0.0;
            // A tracker that stopped (disconnect) leaves its last poses: they are stale, not live.
            if (!s.running && isUsable(t.status)) t.status = ToolStatus::STALE;
            if (it->second.pose && isUsable(t.status)) t.pose = it->second.pose->matrix();
            t.fre_mm = it->second.fre_mm;
        }
        if (last_frame_ && s.running) {
            for (const auto& p : last_frame_->tools) {
                if (p.name == def.name) t.cameras_used = p.cameras_used;
            }
        }
        s.tools.push_back(std::move(t));
    }
    // A camera the tracker stopped reporting is MISSING, and so is every camera when the tracker is down.
    if (!s.running) {
        for (auto& [name, status] : s.cameras) status = CameraStatus::MISSING;
    }
    if (navigator_ && nav_frame_) {
        s.navigation = nav_frame_;
        const double age = msBetween(nav_frame_->timestamp.time, at);
        if (!s.running || age > stale_after_ms_) {
            s.navigation->state = navigation::GuidanceState::INVALID;
            s.navigation->reason = s.running ? "stale: the last frame is " + std::to_string(static_cast<int>(age)) +
                                                   " ms old"
                                             : "tracker not running";
        }
    }
    return s;
}

void TrackingService::setNavigator(std::unique_ptr<navigation::Navigator> navigator) {
    std::lock_guard lock(mutex_);
    navigator_ = std::move(navigator);
    nav_frame_.reset();
}

bool TrackingService::navigating() const {
    std::lock_guard lock(mutex_);
    return navigator_ != nullptr;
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

double TrackingService::processedRateHz() const {
    std::lock_guard lock(mutex_);
    const double s = std::chrono::duration<double>(SteadyClock::now() - started_).count();
    return s > 0 ? static_cast<double>(processed_) / s : 0.0;
}

}  // namespace trident::gui
