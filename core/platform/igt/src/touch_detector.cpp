// Touch (dwell) detection for a tracked pointer; the method is described in the header.
#include "trident/igt/touch_detector.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "trident/sdk/errors.hpp"

namespace trident::igt {

namespace {

constexpr std::size_t kMinWindowSamples = 3;
constexpr double kTimeEps = 1e-9;  // s, timestamp rounding

std::string num(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}

void require(bool ok, const char* field, const std::string& rule, double value) {
    if (!ok) throw ConfigError(field, "must be " + rule + " (got " + num(value) + ")");
}

bool finite(double v) { return std::isfinite(v); }

}  // namespace

void validateTouchOptions(const TouchOptions& o) {
    require(finite(o.window_s) && o.window_s > 0, "window_s", "> 0 s", o.window_s);
    require(finite(o.min_duration_s) && o.min_duration_s >= 0, "min_duration_s", ">= 0 s", o.min_duration_s);
    require(o.min_frames >= 1, "min_frames", ">= 1", static_cast<double>(o.min_frames));
    require(finite(o.max_motion_mm) && o.max_motion_mm >= 0, "max_motion_mm", ">= 0 mm (0: from the jitter)",
            o.max_motion_mm);
    require(finite(o.jitter_quantile) && o.jitter_quantile > 0 && o.jitter_quantile <= 1, "jitter_quantile",
            "in (0, 1]", o.jitter_quantile);
    require(finite(o.tolerance_factor) && o.tolerance_factor > 0, "tolerance_factor", "> 0", o.tolerance_factor);
    require(finite(o.min_tolerance_mm) && o.min_tolerance_mm > 0, "min_tolerance_mm", "> 0 mm", o.min_tolerance_mm);
    require(finite(o.max_tolerance_mm) && o.max_tolerance_mm >= o.min_tolerance_mm, "max_tolerance_mm",
            ">= min_tolerance_mm (" + num(o.min_tolerance_mm) + " mm)", o.max_tolerance_mm);
    require(finite(o.max_gap_s) && o.max_gap_s > 0, "max_gap_s", "> 0 s", o.max_gap_s);
    require(finite(o.max_drift_mm) && o.max_drift_mm > 0, "max_drift_mm", "> 0 mm", o.max_drift_mm);
    require(finite(o.merge_distance_mm) && o.merge_distance_mm >= 0, "merge_distance_mm", ">= 0 mm (0: no merging)",
            o.merge_distance_mm);
}

double touchTolerance(double jitter_mm, const TouchOptions& options) {
    if (options.max_motion_mm > 0) return options.max_motion_mm;
    return std::clamp(options.tolerance_factor * jitter_mm, options.min_tolerance_mm, options.max_tolerance_mm);
}

// Sums are kept relative to the first sample (`origin`) so that the RMS of a few tenths of a mm
// does not drown in coordinates of hundreds of mm.
void TouchDetector::Accumulator::add(const Sample& s) {
    if (n == 0) {
        origin = s.p;
        begin_s = s.t;
        source = s.source;
    }
    const Eigen::Vector3d q = s.p - origin;
    ++n;
    sum += q;
    sum_sq += q.squaredNorm();
    end_s = s.t;
}

void TouchDetector::Accumulator::add(const Accumulator& a) {
    if (a.n == 0) return;
    if (n == 0) {
        *this = a;
        return;
    }
    const Eigen::Vector3d d = a.origin - origin;  // a's samples relative to this origin: q + d
    sum_sq += a.sum_sq + 2.0 * d.dot(a.sum) + static_cast<double>(a.n) * d.squaredNorm();
    sum += a.sum + static_cast<double>(a.n) * d;
    n += a.n;
    if (a.begin_s < begin_s) {
        begin_s = a.begin_s;
        source = a.source;
    }
    end_s = std::max(end_s, a.end_s);
}

Eigen::Vector3d TouchDetector::Accumulator::mean() const { return origin + sum / static_cast<double>(n); }

Touch TouchDetector::Accumulator::touch(std::size_t merged) const {
    Touch t;
    const double nn = static_cast<double>(n);
    const Eigen::Vector3d m = sum / nn;
    t.point = origin + m;
    t.frames = n;
    t.rms_mm = std::sqrt(std::max(0.0, sum_sq / nn - m.squaredNorm()));
    t.begin_s = begin_s;
    t.end_s = end_s;
    t.source = source;
    t.merged = merged;
    return t;
}

TouchDetector::TouchDetector(TouchOptions options, std::optional<double> tolerance_mm)
    : options_(std::move(options)), fixed_tolerance_mm_(tolerance_mm) {
    validateTouchOptions(options_);
    if (tolerance_mm) require(finite(*tolerance_mm) && *tolerance_mm > 0, "tolerance_mm", "> 0 mm", *tolerance_mm);
}

std::optional<double> TouchDetector::jitterMm() const {
    if (window_rms_.empty()) return std::nullopt;
    std::vector<double> v(window_rms_.begin(), window_rms_.end());
    const double pos = std::ceil(options_.jitter_quantile * static_cast<double>(v.size())) - 1.0;
    const auto k = static_cast<std::size_t>(std::clamp(pos, 0.0, static_cast<double>(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
}

double TouchDetector::toleranceMm() const {
    if (fixed_tolerance_mm_) return *fixed_tolerance_mm_;
    return touchTolerance(jitterMm().value_or(0.0), options_);
}

void TouchDetector::checkTime(double t_s) {
    if (!finite(t_s)) throw ConfigError("t_s", "the timestamp is not finite");
    if (last_t_s_ && t_s < *last_t_s_ - kTimeEps) {
        throw ConfigError("t_s", "timestamp " + num(t_s) + " s is earlier than the one before (" + num(*last_t_s_) +
                                     " s)");
    }
    last_t_s_ = t_s;
}

std::optional<TouchUpdate> TouchDetector::addTip(double t_s, const Eigen::Vector3d& tip_mm, const std::string& source) {
    checkTime(t_s);
    if (!tip_mm.allFinite()) {
        throw ConfigError(source.empty() ? std::string("tip_mm") : source, "the tip position is not finite");
    }
    std::optional<TouchUpdate> out;
    if (last_pose_s_ && t_s - *last_pose_s_ > options_.max_gap_s) {
        out = close();
        window_.clear();
    }
    last_pose_s_ = t_s;
    window_.push_back({t_s, tip_mm, source});
    // The fewest latest samples that span window_s.
    while (window_.size() > kMinWindowSamples && t_s - window_[1].t >= options_.window_s - kTimeEps) window_.pop_front();
    if (window_.size() < kMinWindowSamples || t_s - window_.front().t < options_.window_s - kTimeEps) return out;

    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& s : window_) mean += s.p;
    mean /= static_cast<double>(window_.size());
    double ss = 0.0, max_dev = 0.0;
    for (const auto& s : window_) {
        const double d = (s.p - mean).norm();
        ss += d * d;
        max_dev = std::max(max_dev, d);
    }
    window_rms_.push_back(std::sqrt(ss / static_cast<double>(window_.size())));
    ++windows_;
    if (!fixed_tolerance_mm_ && window_rms_.size() > kLiveJitterWindows) window_rms_.pop_front();
    const bool still = max_dev <= toleranceMm();

    if (!still) {
        if (current_) out = close();
        return out;
    }
    if (current_ && (tip_mm - current_->mean()).norm() > options_.max_drift_mm) {
        out = close();
        current_ = Accumulator{};
        current_->add(window_.back());
        return out;
    }
    if (!current_) {
        current_ = Accumulator{};
        for (const auto& s : window_) current_->add(s);
    } else {
        current_->add(window_.back());
    }
    return out;
}

std::optional<TouchUpdate> TouchDetector::addNoPose(double t_s) {
    checkTime(t_s);
    if (last_pose_s_ && t_s - *last_pose_s_ > options_.max_gap_s) {
        window_.clear();
        return close();
    }
    return std::nullopt;
}

std::optional<TouchUpdate> TouchDetector::finish() {
    window_.clear();
    last_pose_s_.reset();
    return close();
}

std::optional<Touch> TouchDetector::current() const {
    if (!current_) return std::nullopt;
    return current_->touch(1);
}

std::optional<TouchUpdate> TouchDetector::close() {
    if (!current_) return std::nullopt;
    const Accumulator acc = *current_;
    current_.reset();
    if (acc.n < options_.min_frames || acc.end_s - acc.begin_s < options_.min_duration_s - kTimeEps) return std::nullopt;
    TouchUpdate u;
    u.taken = acc.touch(1);
    taken_.push_back(u.taken);
    std::optional<std::size_t> nearest;
    double best = options_.merge_distance_mm;
    for (std::size_t k = 0; k < touches_.size(); ++k) {
        const double d = (touches_[k].point - u.taken.point).norm();
        if (d <= best && options_.merge_distance_mm > 0) {
            best = d;
            nearest = k;
        }
    }
    if (nearest) {
        merged_sums_[*nearest].add(acc);
        touches_[*nearest] = merged_sums_[*nearest].touch(touches_[*nearest].merged + 1);
        u.index = *nearest;
        u.merged = true;
    } else {
        merged_sums_.push_back(acc);
        touches_.push_back(u.taken);
        u.index = touches_.size() - 1;
    }
    return u;
}

StillJitter measureStillJitter(const std::vector<double>& timestamps_s, const std::vector<Eigen::Vector3d>& tips_mm,
                               const TouchOptions& options) {
    if (timestamps_s.size() != tips_mm.size()) {
        throw ConfigError("tips_mm", std::to_string(tips_mm.size()) + " tips for " +
                                         std::to_string(timestamps_s.size()) + " timestamps");
    }
    // The windows are the detector's; its tolerance plays no part in their RMS.
    TouchDetector d(options, options.max_tolerance_mm);
    for (std::size_t i = 0; i < tips_mm.size(); ++i) d.addTip(timestamps_s[i], tips_mm[i]);
    const auto jitter = d.jitterMm();
    if (!jitter) {
        const double span = timestamps_s.empty() ? 0.0 : timestamps_s.back() - timestamps_s.front();
        throw ConfigError("window_s", "no stillness window in " + std::to_string(tips_mm.size()) + " samples over " +
                                          num(span) + " s (a window spans " + num(options.window_s) + " s and " +
                                          std::to_string(kMinWindowSamples) + " samples, without a gap over " +
                                          num(options.max_gap_s) + " s)");
    }
    return {*jitter, d.windows()};
}

TouchDetection detectTouches(const std::vector<double>& timestamps_s, const std::vector<Eigen::Vector3d>& tips_mm,
                             const std::vector<std::string>& sources, const TouchOptions& options) {
    validateTouchOptions(options);
    if (!sources.empty() && sources.size() != tips_mm.size()) {
        throw ConfigError("sources", std::to_string(sources.size()) + " sources for " + std::to_string(tips_mm.size()) +
                                         " tips");
    }
    TouchDetection out;
    try {
        const auto j = measureStillJitter(timestamps_s, tips_mm, options);
        out.jitter_mm = j.jitter_mm;
        out.windows = j.windows;
    } catch (const ConfigError& e) {
        if (e.where() != "window_s") throw;  // too short a track has no touch
    }
    out.tolerance_mm = touchTolerance(out.jitter_mm, options);
    TouchDetector d(options, out.tolerance_mm);
    for (std::size_t i = 0; i < tips_mm.size(); ++i) {
        d.addTip(timestamps_s[i], tips_mm[i], sources.empty() ? std::string() : sources[i]);
    }
    d.finish();
    out.touches = d.touches();
    out.taken = d.taken();
    return out;
}

}  // namespace trident::igt
