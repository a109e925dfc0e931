#include "trident/genicam/triplet_assembler.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace trident::genicam {
namespace {

double millis(SteadyClock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

SteadyClock::duration fromMillis(double ms) {
    return std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double, std::milli>(ms));
}

// Largest forward frame-id step taken as a continuation of the same counter (GigE Vision 1.x block
// ids are 16-bit and wrap; a restarted camera starts again from its own origin).
constexpr std::uint64_t kMaxIdStep = 1u << 15;

}  // namespace

std::string AssemblerSettings::validate() const {
    if (cameras.empty()) return "at least one camera is needed";
    for (std::size_t i = 0; i < cameras.size(); ++i) {
        if (cameras[i].empty()) return "camera " + std::to_string(i) + " has an empty name";
        for (std::size_t j = 0; j < i; ++j)
            if (cameras[i] == cameras[j]) return "duplicate camera name '" + cameras[i] + "'";
    }
    if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) return "rate_hz must be positive";
    const double period_ms = 1000.0 / rate_hz;
    if (!(tolerance_ms > 0.0) || tolerance_ms >= 0.5 * period_ms)
        return "tolerance_ms must be in (0, " + std::to_string(0.5 * period_ms) + ") ms, half the period at " +
               std::to_string(rate_hz) + " Hz";
    if (!(max_wait_ms >= tolerance_ms) || !std::isfinite(max_wait_ms))
        return "max_wait_ms must be at least tolerance_ms";
    if (min_cameras < 1 || static_cast<std::size_t>(min_cameras) > cameras.size())
        return "min_cameras must be in [1, " + std::to_string(cameras.size()) + "]";
    if (queue_capacity < 1) return "queue_capacity must be at least 1";
    return {};
}

TripletAssembler::TripletAssembler(AssemblerSettings settings) : settings_(std::move(settings)) {
    if (const auto bad = settings_.validate(); !bad.empty()) throw std::invalid_argument(bad);
    cams_.resize(settings_.cameras.size());
    counters_.cameras.resize(settings_.cameras.size());
}

std::size_t TripletAssembler::onlineCount() const {
    return static_cast<std::size_t>(std::count_if(cams_.begin(), cams_.end(), [](const auto& c) { return c.online; }));
}

void TripletAssembler::setOnline(std::size_t camera, bool online, const std::string& reason) {
    auto& cam = cams_.at(camera);
    cam.online = online;
    cam.offline_reason = online ? std::string{} : reason;
    // A new connection restarts the camera's frame counter.
    cam.last_frame_id.reset();
    if (!online) closeFinalSets();
}

void TripletAssembler::push(IncomingFrame frame) {
    const std::size_t c = frame.camera;
    if (c >= cams_.size()) throw std::out_of_range("TripletAssembler::push: camera index out of range");
    auto& counters = counters_.cameras[c];
    ++counters.received;
    auto& cam = cams_[c];
    if (!cam.last_time || frame.time > *cam.last_time) cam.last_time = frame.time;

    const auto tol = fromMillis(settings_.tolerance_ms);
    if (last_closed_time_ && frame.time <= *last_closed_time_ + tol) {
        ++counters.late;
        ++counters.discarded;
        closeFinalSets();
        return;
    }
    OpenSet* best = nullptr;
    SteadyClock::duration best_gap = SteadyClock::duration::max();
    for (auto& set : open_) {
        if (set.frames[c]) continue;
        const auto gap = frame.time > set.time ? frame.time - set.time : set.time - frame.time;
        if (gap <= tol && gap < best_gap) {
            best = &set;
            best_gap = gap;
        }
    }
    if (!best) {
        OpenSet set;
        set.time = frame.time;
        set.first_arrival = frame.arrival;
        set.frames.resize(cams_.size());
        const auto pos = std::upper_bound(open_.begin(), open_.end(), frame.time,
                                          [](const auto& t, const OpenSet& s) { return t < s.time; });
        best = &*open_.insert(pos, std::move(set));
    }
    best->frames[c] = std::move(frame);
    ++best->count;
    closeFinalSets();
}

void TripletAssembler::poll(SteadyClock::time_point now) {
    const auto wait = fromMillis(settings_.max_wait_ms);
    while (!open_.empty() && open_.front().first_arrival + wait <= now) {
        OpenSet set = std::move(open_.front());
        open_.pop_front();
        close(std::move(set));
    }
    closeFinalSets();
}

std::optional<SteadyClock::time_point> TripletAssembler::nextDeadline() const {
    if (open_.empty()) return std::nullopt;
    return open_.front().first_arrival + fromMillis(settings_.max_wait_ms);
}

bool TripletAssembler::isFinal(const OpenSet& set) const {
    const auto tol = fromMillis(settings_.tolerance_ms);
    for (std::size_t k = 0; k < cams_.size(); ++k) {
        if (set.frames[k] || !cams_[k].online) continue;
        if (cams_[k].last_time && *cams_[k].last_time > set.time + tol) continue;  // it has moved past
        return false;
    }
    return true;
}

void TripletAssembler::closeFinalSets() {
    // Front first: a newer set never closes before an older one, so sets leave in time order.
    while (!open_.empty() && isFinal(open_.front())) {
        OpenSet set = std::move(open_.front());
        open_.pop_front();
        close(std::move(set));
    }
}

std::uint64_t TripletAssembler::assignIndex(const OpenSet& set) {
    // Time says how many periods passed since the previous indexed set.
    std::optional<std::uint64_t> by_time;
    std::uint64_t steps = 1;
    if (last_index_) {
        const double periods = millis(set.time - last_index_time_) * settings_.rate_hz / 1000.0;
        steps = static_cast<std::uint64_t>(std::max<long long>(1, std::llround(periods)));
        by_time = *last_index_ + steps;
    }
    // Each camera's frame id, counted on from its previous set, votes; a vote far from what time
    // says (a restarted counter) is not taken.
    const double slack = 1.0 + 0.01 * static_cast<double>(steps);
    std::map<std::uint64_t, int> votes;
    std::vector<std::optional<std::uint64_t>> predicted(cams_.size());
    for (std::size_t k = 0; k < cams_.size(); ++k) {
        if (!set.frames[k] || !cams_[k].last_frame_id) continue;
        const std::uint64_t id = set.frames[k]->frame_id, prev = *cams_[k].last_frame_id;
        if (id <= prev || id - prev >= kMaxIdStep) continue;
        const std::uint64_t candidate = cams_[k].last_index + (id - prev);
        predicted[k] = candidate;
        if (last_index_ && candidate <= *last_index_) continue;
        if (by_time && std::abs(static_cast<double>(candidate) - static_cast<double>(*by_time)) > slack) continue;
        ++votes[candidate];
    }
    std::uint64_t index = by_time.value_or(0);
    int best = 0;
    for (const auto& [candidate, n] : votes) {
        const auto distance = [&](std::uint64_t v) {
            return by_time ? std::abs(static_cast<double>(v) - static_cast<double>(*by_time)) : 0.0;
        };
        if (n > best || (n == best && distance(candidate) < distance(index))) {
            best = n;
            index = candidate;
        }
    }
    for (std::size_t k = 0; k < cams_.size(); ++k) {
        if (!set.frames[k]) continue;
        // A camera with a history whose id does not lead to this index is re-synced.
        if (cams_[k].last_frame_id && (!predicted[k] || *predicted[k] != index)) ++counters_.cameras[k].id_resyncs;
        cams_[k].last_frame_id = set.frames[k]->frame_id;
        cams_[k].last_index = index;
    }
    last_index_ = index;
    last_index_time_ = set.time;
    return index;
}

void TripletAssembler::close(OpenSet set) {
    last_closed_time_ = last_closed_time_ ? std::max(*last_closed_time_, set.time) : set.time;
    if (set.count < settings_.min_cameras) {
        ++counters_.sets_dropped;
        for (std::size_t k = 0; k < cams_.size(); ++k) {
            if (set.frames[k]) {
                ++counters_.cameras[k].discarded;
            } else if (cams_[k].online) {
                ++counters_.cameras[k].missed;
            }
        }
        return;
    }
    const std::uint64_t index = assignIndex(set);
    std::vector<SteadyClock::time_point> times;
    for (const auto& f : set.frames)
        if (f) times.push_back(f->time);
    std::sort(times.begin(), times.end());
    const auto median = times[times.size() / 2];

    FrameSet out;
    out.trigger_index = index;
    for (std::size_t k = 0; k < cams_.size(); ++k) {
        CameraFrame& cf = out.cameras[settings_.cameras[k]];
        cf.trigger_index = index;
        auto& counters = counters_.cameras[k];
        if (set.frames[k]) {
            cf.status = CameraStatus::OK;
            cf.timestamp = {set.frames[k]->time, index};
            cf.image = std::move(set.frames[k]->image);
            const double skew = std::abs(millis(set.frames[k]->time - median));
            counters.skew_ms_sum += skew;
            counters.skew_ms_max = std::max(counters.skew_ms_max, skew);
            ++counters.skew_count;
        } else {
            cf.status = CameraStatus::MISSING;
            cf.timestamp = {median, index};
            if (!cams_[k].online) {
                cf.error = "camera offline: " + (cams_[k].offline_reason.empty() ? std::string("not connected")
                                                                                   : cams_[k].offline_reason);
            } else {
                cf.error = "no frame for trigger " + std::to_string(index) + " (dropped or late)";
                ++counters.missed;
            }
        }
    }
    if (set.count == static_cast<int>(cams_.size())) {
        ++counters_.sets_complete;
    } else {
        ++counters_.sets_incomplete;
    }
    ready_.push_back(std::move(out));
    while (ready_.size() > settings_.queue_capacity) {
        for (std::size_t k = 0; k < cams_.size(); ++k) {
            const auto it = ready_.front().cameras.find(settings_.cameras[k]);
            if (it != ready_.front().cameras.end() && it->second.image) ++counters_.cameras[k].discarded;
        }
        ready_.pop_front();
        ++counters_.sets_overflowed;
    }
}

std::optional<FrameSet> TripletAssembler::pop() {
    if (ready_.empty()) return std::nullopt;
    FrameSet out = std::move(ready_.front());
    ready_.pop_front();
    for (std::size_t k = 0; k < cams_.size(); ++k) {
        const auto it = out.cameras.find(settings_.cameras[k]);
        if (it != out.cameras.end() && it->second.image) ++counters_.cameras[k].delivered;
    }
    return out;
}

void TripletAssembler::reset() {
    open_.clear();
    ready_.clear();
    last_closed_time_.reset();
    last_index_.reset();
    for (auto& c : cams_) {
        c.last_time.reset();
        c.last_frame_id.reset();
        c.last_index = 0;
    }
}

SteadyClock::time_point ClockMapper::map(std::int64_t device_ns, SteadyClock::time_point arrival) {
    const std::int64_t arrival_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(arrival.time_since_epoch()).count();
    // A device clock that went back by more than a second or leapt ahead by more than a minute was
    // reset (a restarted camera). Small steps back are frames of several cameras on one shared clock.
    if (last_device_ns_ && (device_ns < *last_device_ns_ - 1'000'000'000LL || device_ns - *last_device_ns_ > 60'000'000'000LL))
        reset();
    last_device_ns_ = device_ns;
    const std::int64_t delay = arrival_ns - device_ns;
    if (!estimate_ns_) {
        estimate_ns_ = delay;
        next_ns_ = delay;
        seen_ = 0;
    } else {
        estimate_ns_ = std::min(*estimate_ns_, delay);
        next_ns_ = next_ns_ ? std::min(*next_ns_, delay) : delay;
        if (++seen_ >= window_) {
            estimate_ns_ = *next_ns_;  // lets the offset follow a drift that lengthens the delay
            next_ns_.reset();
            seen_ = 0;
        }
    }
    if (total_ < warmup_ || max_step_ns_ <= 0) {
        used_ns_ = *estimate_ns_;
    } else {
        used_ns_ += std::clamp(*estimate_ns_ - used_ns_, -max_step_ns_, max_step_ns_);
    }
    ++total_;
    return SteadyClock::time_point(
        std::chrono::duration_cast<SteadyClock::duration>(std::chrono::nanoseconds(device_ns + used_ns_)));
}

void ClockMapper::reset() {
    seen_ = 0;
    total_ = 0;
    estimate_ns_.reset();
    next_ns_.reset();
    used_ns_ = 0;
    last_device_ns_.reset();
}

}  // namespace trident::genicam
