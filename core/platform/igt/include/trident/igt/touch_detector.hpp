#pragma once
// Touch (dwell) detection for a tracked pointer: where its tip was held on a fiducial, from a
// recording or from the live stream, one sample at a time.
//
// Everything is done on tip positions p(t) in the reference frame (mm): a tip pivoting in a divot
// moves little even when the handle swings, so a wobbling touch stays one touch.
//
// Method, in the order it runs:
// 1. Stillness window. At each sample the trailing window is the fewest latest samples that span
//    at least `window_s` (and at least 3 samples), none across a gap (below). Its RMS is
//    r = sqrt(mean_k |p_k - mean|^2); it is still when every p_k lies within `tolerance` of the
//    window's mean (the tip held within the tolerance for the window's time).
// 2. Tolerance from the pointer's jitter. The still-jitter is the `jitter_quantile` quantile of r
//    over the windows (default the lower quartile: windows that contain a move have r of mm to
//    tens of mm, so the estimate holds while at least a quarter of the windows are still);
//    tolerance = clamp(tolerance_factor * jitter, min_tolerance_mm, max_tolerance_mm), or
//    `max_motion_mm` when that is set (> 0). For Gaussian jitter of sigma per axis r ~ sqrt(3)
//    sigma and the farthest of 30 samples lies ~3.3 sigma from the mean, so the default factor 5
//    (~8.7 sigma) keeps jitter inside; a pivoting tip's wobble is part of the measured jitter.
//    Batch detection measures the jitter over the whole recording first; the live detector uses
//    the quantile of the latest kLiveJitterWindows windows (~2 min at 30 Hz).
// 3. Touch. A run of still windows: it begins with every sample of its first still window and
//    takes the newest sample of each following still window. It ends at the first window that is
//    not still, at a gap (no pose for longer than `max_gap_s`, or samples further apart than
//    that), at `finish()`, or when the newest sample lies farther than `max_drift_mm` from the
//    touch's mean (a tip sliding along a surface; a new touch then begins with that sample).
//    A touch shorter than `min_duration_s` (first to last sample) or with fewer than
//    `min_frames` samples is dropped.
// 4. Merge. A touch whose mean lies within `merge_distance_mm` of a touch taken before (after
//    merging) is merged into the nearest one: point = mean of all their samples, rms_mm over all
//    of them, begin_s of the first, end_s of the last, source of the first, `merged` counts them.
//    Rests away from any fiducial are touches too; the correspondence step of registration
//    (registration::findCorrespondence) leaves them out, not the detector.
//
// Refusals (ConfigError naming the field): options out of range (validateTouchOptions), a
// non-finite timestamp or tip, a timestamp earlier than the one before.
#include <Eigen/Core>
#include <cstddef>
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace trident::igt {

struct TouchOptions {
    double window_s = 0.5;          // stillness window, s (> 0)
    double min_duration_s = 0.5;    // shortest touch, first to last sample, s (>= 0)
    std::size_t min_frames = 5;     // fewest samples of a touch (>= 1)
    double max_motion_mm = 0.0;     // fixed tolerance, mm; 0: from the measured jitter (>= 0)
    double jitter_quantile = 0.25;  // quantile of the window RMS taken as the still-jitter, (0, 1]
    double tolerance_factor = 5.0;  // tolerance = factor * jitter (> 0)
    double min_tolerance_mm = 0.5;  // bounds of the tolerance from the jitter (0 < min <= max)
    double max_tolerance_mm = 3.0;
    double max_gap_s = 0.25;           // a longer time without a pose ends a touch (> 0)
    double max_drift_mm = 5.0;         // a touch whose tip leaves its mean by more is split (> 0)
    double merge_distance_mm = 2.0;    // touches whose means are closer are one (>= 0; 0: no merging)
};

// ConfigError("<field>", "...") for the first option out of range, in the order of the struct.
void validateTouchOptions(const TouchOptions& options);

// clamp(tolerance_factor * jitter_mm, min_tolerance_mm, max_tolerance_mm), or max_motion_mm when set.
double touchTolerance(double jitter_mm, const TouchOptions& options);

// One touch: where the tip was held, in the reference frame.
struct Touch {
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  // mean tip position, mm
    std::size_t frames = 0;                           // samples
    double rms_mm = 0.0;                              // RMS distance of the samples from `point`
    double begin_s = 0.0, end_s = 0.0;                // first and last sample
    std::string source;                               // of the first sample, e.g. "file.mha:LINE"
    std::size_t merged = 1;                           // touches merged into this one
};

// A touch as it is taken, and where it went.
struct TouchUpdate {
    Touch taken;             // this touch alone
    std::size_t index = 0;   // its touch in touches() (after merging)
    bool merged = false;     // merged into a touch taken before
};

// The incremental detector (steps 1, 3, 4 above; step 2 with the latest windows unless the
// tolerance is given). Not thread-safe; one per pointer stream.
class TouchDetector {
public:
    static constexpr std::size_t kLiveJitterWindows = 4096;

    // Validates `options`. `tolerance_mm` (> 0) fixes the tolerance, as a batch run does after
    // measuring the jitter; without it the tolerance is max_motion_mm when set, else it follows
    // the jitter of the latest kLiveJitterWindows windows.
    explicit TouchDetector(TouchOptions options = {}, std::optional<double> tolerance_mm = std::nullopt);

    // The tip at time t_s (s, not decreasing), reference frame, mm. Returns the touch this sample
    // ended, if any (already in touches()).
    std::optional<TouchUpdate> addTip(double t_s, const Eigen::Vector3d& tip_mm, const std::string& source = {});
    // No usable pose at t_s: ends the touch in progress once no pose has come for max_gap_s.
    std::optional<TouchUpdate> addNoPose(double t_s);
    // End of the stream: ends the touch in progress.
    std::optional<TouchUpdate> finish();

    // The still period in progress (it may not yet be long enough to count), for display.
    std::optional<Touch> current() const;
    // The touches taken so far, merged, in the order of their first touch.
    const std::vector<Touch>& touches() const { return touches_; }
    // Every touch as it was taken, in time order, before merging.
    const std::vector<Touch>& taken() const { return taken_; }

    double toleranceMm() const;              // in use now
    std::optional<double> jitterMm() const;  // of the windows kept (none before the first window)
    std::size_t windows() const { return windows_; }  // windows evaluated

private:
    struct Sample {
        double t;
        Eigen::Vector3d p;
        std::string source;
    };
    struct Accumulator {
        std::size_t n = 0;
        Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // the first sample; sums are relative to it
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        double sum_sq = 0.0;
        double begin_s = 0.0, end_s = 0.0;
        std::string source;
        void add(const Sample& s);
        void add(const Accumulator& a);
        Eigen::Vector3d mean() const;
        Touch touch(std::size_t merged) const;
    };
    void checkTime(double t_s);
    std::optional<TouchUpdate> close();

    TouchOptions options_;
    std::optional<double> fixed_tolerance_mm_;
    std::deque<Sample> window_;
    std::optional<double> last_pose_s_;
    std::optional<double> last_t_s_;
    std::optional<Accumulator> current_;
    std::deque<double> window_rms_;  // every window's RMS with a given tolerance, else the latest
    std::size_t windows_ = 0;
    std::vector<Touch> touches_;
    std::vector<Accumulator> merged_sums_;  // parallel to touches_
    std::vector<Touch> taken_;
};

// The still-jitter of a tip track (step 2): the jitter_quantile quantile of the RMS of every
// stillness window; `windows` is how many there were. Fewer than one window (a track shorter than
// window_s) is a ConfigError. `timestamps_s` and `tips_mm` are parallel.
struct StillJitter {
    double jitter_mm = 0.0;
    std::size_t windows = 0;
};
StillJitter measureStillJitter(const std::vector<double>& timestamps_s, const std::vector<Eigen::Vector3d>& tips_mm,
                               const TouchOptions& options = {});

// Batch detection over a tip track: measures the jitter, sets the tolerance, runs a TouchDetector
// with it over every sample and finishes it. `sources` is empty or parallel to the samples.
struct TouchDetection {
    std::vector<Touch> touches;  // merged, in the order of their first touch
    std::vector<Touch> taken;    // every touch as taken, time order
    double jitter_mm = 0.0;
    std::size_t windows = 0;
    double tolerance_mm = 0.0;
};
TouchDetection detectTouches(const std::vector<double>& timestamps_s, const std::vector<Eigen::Vector3d>& tips_mm,
                             const std::vector<std::string>& sources = {}, const TouchOptions& options = {});

}  // namespace trident::igt
