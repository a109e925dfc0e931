// Touch detection on synthetic pointer streams with known truth: the jitter measured and the
// tolerance set from it, a tip wobbling in a divot (handle swinging) as one touch, a rest away
// from the fiducials, a repeated touch merged, gaps, a sliding tip, the live detector's in-progress
// touch, and the refusals.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "trident/igt/touch_detector.hpp"
#include "trident/igt/tracking_sequence.hpp"
#include "trident/sdk/errors.hpp"

using namespace trident;
using namespace trident::igt;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A pointer stream at `rate_hz`: the tip held at points, or moving between them.
struct Stream {
    double rate_hz = 30.0;
    std::vector<double> t;
    std::vector<Eigen::Vector3d> tip;
    std::mt19937 rng{7};

    double now() const { return t.empty() ? 0.0 : t.back() + 1.0 / rate_hz; }
    void hold(const Eigen::Vector3d& p, double seconds, double sigma_mm) {
        std::normal_distribution<double> n(0.0, sigma_mm);
        const int k = static_cast<int>(std::lround(seconds * rate_hz));
        for (int i = 0; i < k; ++i) {
            t.push_back(now());
            tip.push_back(p + Eigen::Vector3d(n(rng), n(rng), n(rng)));
        }
    }
    // From the last tip to `p` in `seconds`, smoothly (cosine profile), through a point lifted by 20 mm.
    void move(const Eigen::Vector3d& p, double seconds) {
        const Eigen::Vector3d a = tip.back();
        const int k = static_cast<int>(std::lround(seconds * rate_hz));
        for (int i = 1; i <= k; ++i) {
            const double s = 0.5 - 0.5 * std::cos(kPi * i / k);
            t.push_back(now());
            tip.push_back(a + (p - a) * s + Eigen::Vector3d(0, 0, 20.0 * std::sin(kPi * s)));
        }
    }
};

}  // namespace

TEST(TouchDetector, StillJitterSetsTheTolerance) {
    // A still tip with Gaussian noise sigma per axis: window RMS ~ sqrt(3 (n-1)/n) sigma; the lower
    // quartile of 16-sample windows lies within ~10 % below it.
    for (const double sigma : {0.02, 0.1, 0.3}) {
        Stream s;
        s.hold({10, 20, 30}, 10.0, sigma);
        const auto det = detectTouches(s.t, s.tip);
        const double expected = std::sqrt(3.0 * 15.0 / 16.0) * sigma;
        EXPECT_NEAR(det.jitter_mm, expected, 0.15 * expected) << "sigma " << sigma;
        EXPECT_GT(det.windows, 280U);
        const TouchOptions o;
        EXPECT_DOUBLE_EQ(det.tolerance_mm, std::clamp(o.tolerance_factor * det.jitter_mm, o.min_tolerance_mm,
                                                      o.max_tolerance_mm));
        ASSERT_EQ(det.touches.size(), 1U) << "sigma " << sigma;
        EXPECT_LT((det.touches[0].point - Eigen::Vector3d(10, 20, 30)).norm(), 3 * sigma / std::sqrt(300.0) * 3);
        EXPECT_EQ(det.touches[0].frames, 300U);
        EXPECT_NEAR(det.touches[0].rms_mm, std::sqrt(3.0) * sigma, 0.1 * sigma);
    }
    // 5 x 0.034 mm is below the lower bound, 5 x 0.8 mm above the upper one.
    EXPECT_DOUBLE_EQ(touchTolerance(0.034, {}), 0.5);
    EXPECT_DOUBLE_EQ(touchTolerance(0.8, {}), 3.0);
    EXPECT_DOUBLE_EQ(touchTolerance(0.2, {}), 1.0);
    TouchOptions fixed;
    fixed.max_motion_mm = 0.7;
    EXPECT_DOUBLE_EQ(touchTolerance(0.2, fixed), 0.7);
}

TEST(TouchDetector, WobblingTouchesRestsAndARepeatedTouch) {
    // The pointer lies still away from the fiducials, touches F1, F2, F3 and F1 again while its
    // handle swings +-25 degrees about the tip (1 Hz), then lies still again. Its tip calibration is
    // 0.3 mm off, so the computed tip wobbles by ~0.15 mm; the handle's origin moves ~50 mm.
    const std::vector<Eigen::Vector3d> fid = {{0, 0, 0}, {40, 5, -3}, {10, 45, 6}};
    const Eigen::Vector3d rest_a(-80, 60, 40), rest_b(90, -70, 30);
    const Eigen::Vector3d tip_true(0, 0, 120), tip_used = tip_true + Eigen::Vector3d(0.3, 0, 0);
    Stream s;
    s.hold(rest_a, 3.0, 0.02);
    const std::vector<int> order = {0, 1, 2, 0};
    for (int k : order) {
        s.move(fid[static_cast<std::size_t>(k)], 1.0);
        s.hold(fid[static_cast<std::size_t>(k)], 4.0, 0.05);
    }
    s.move(rest_b, 1.0);
    s.hold(rest_b, 3.0, 0.02);

    ToolPoseRecording rec;
    double max_handle_motion = 0.0;
    for (std::size_t i = 0; i < s.t.size(); ++i) {
        const double a = 25.0 * kPi / 180.0 * std::sin(2 * kPi * s.t[i]);
        const Eigen::Matrix3d R = (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(0.6 * a, Eigen::Vector3d::UnitX())).toRotationMatrix();
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.linear() = R;
        pose.translation() = s.tip[i] - R * tip_true;
        rec.samples.push_back({pose, "wobble.mha:" + std::to_string(18 + 4 * i)});
        rec.timestamps_s.push_back(s.t[i]);
    }
    // The first hold on F1 is samples 120..239 (3 s rest and a 1 s move at 30 Hz before it).
    for (std::size_t i = 120; i < 240; ++i) {
        max_handle_motion = std::max(
            max_handle_motion, (rec.samples[i].pose.translation() - rec.samples[120].pose.translation()).norm());
    }
    const auto det = detectTouches(rec, tip_used);
    ASSERT_EQ(det.touches.size(), 5U) << "rest, F1 (twice), F2, F3, rest";
    ASSERT_EQ(det.taken.size(), 6U);
    EXPECT_LT((det.touches[0].point - rest_a).norm(), 0.35);
    EXPECT_LT((det.touches[4].point - rest_b).norm(), 0.35);
    for (std::size_t k = 0; k < fid.size(); ++k) {
        // The 0.3 mm calibration error shows up as a bias of at most 0.3 mm; the wobble averages out.
        EXPECT_LT((det.touches[k + 1].point - fid[k]).norm(), 0.35) << "fiducial " << k;
        EXPECT_LT(det.touches[k + 1].rms_mm, 0.35) << "fiducial " << k;
    }
    const Touch& f1 = det.touches[1];
    EXPECT_EQ(f1.merged, 2U);
    EXPECT_EQ(det.touches[2].merged, 1U);
    EXPECT_EQ(f1.frames, det.taken[1].frames + det.taken[4].frames);
    EXPECT_DOUBLE_EQ(f1.begin_s, det.taken[1].begin_s);
    EXPECT_DOUBLE_EQ(f1.end_s, det.taken[4].end_s);
    EXPECT_EQ(f1.source, det.taken[1].source);
    EXPECT_EQ(f1.source.rfind("wobble.mha:", 0), 0U);
    // Each 4 s hold is one touch, less the first window's approach frames.
    for (std::size_t k = 1; k <= 4; ++k) {
        EXPECT_GE(det.taken[k].frames, 110U) << k;
        EXPECT_LE(det.taken[k].frames, 125U) << k;
    }
    EXPECT_GT(max_handle_motion, 40.0);  // while the handle moved a lot
    EXPECT_GT(det.tolerance_mm, 0.0);
}

TEST(TouchDetector, GapsDropoutsAndASlidingTip) {
    TouchOptions o;
    o.max_motion_mm = 0.5;
    // A 0.1 s dropout inside a touch is bridged; a 0.5 s one ends it (the touch is taken when the
    // gap exceeds max_gap_s, before the pose returns).
    TouchDetector d(o);
    double t = 0.0;
    const Eigen::Vector3d p(1, 2, 3);
    for (; t < 2.0; t += 0.02) d.addTip(t, p);
    d.addNoPose(t);
    d.addNoPose(t + 0.05);
    for (t += 0.1; t < 4.0; t += 0.02) EXPECT_FALSE(d.addTip(t, p));
    EXPECT_FALSE(d.addNoPose(t));
    EXPECT_FALSE(d.addNoPose(t + 0.2));
    const auto ended = d.addNoPose(t + 0.3);
    ASSERT_TRUE(ended);
    EXPECT_EQ(ended->index, 0U);
    EXPECT_GE(ended->taken.frames, 190U);
    EXPECT_NEAR(ended->taken.end_s - ended->taken.begin_s, 4.0, 0.05);
    for (t += 0.5; t < 6.0; t += 0.02) d.addTip(t, p);
    const auto last = d.finish();
    ASSERT_TRUE(last);
    EXPECT_TRUE(last->merged);
    ASSERT_EQ(d.touches().size(), 1U);
    EXPECT_EQ(d.touches()[0].merged, 2U);

    // A tip sliding at 2 mm/s is still within every 0.5 s window (1 mm span), but it leaves its
    // touch's mean by more than max_drift_mm: 12 mm in 6 s are cut into pieces of ~10 mm.
    TouchOptions wide = o;
    wide.max_motion_mm = 0.8;
    TouchDetector slide(wide);
    for (double u = 0.0; u <= 6.0; u += 0.02) slide.addTip(u, Eigen::Vector3d(2.0 * u, 0, 0));
    slide.finish();
    ASSERT_GE(slide.taken().size(), 2U);
    for (const auto& k : slide.taken()) EXPECT_LE(k.end_s - k.begin_s, 5.5);
}

TEST(TouchDetector, LiveDetectorReportsTheTouchInProgressAndEachTouchTaken) {
    // Live: no tolerance given; it follows the jitter of the windows seen so far.
    Stream s;
    s.hold({0, 0, 0}, 0.1, 0.01);
    s.move({30, 0, 0}, 1.0);
    s.hold({30, 0, 0}, 2.0, 0.05);
    s.move({0, 30, 0}, 1.0);
    s.hold({0, 30, 0}, 2.0, 0.05);
    s.move({30, 0.5, 0}, 1.0);
    s.hold({30, 0.5, 0}, 2.0, 0.05);
    TouchDetector d;
    std::vector<TouchUpdate> updates;
    bool saw_in_progress = false;
    for (std::size_t i = 0; i < s.t.size(); ++i) {
        if (auto u = d.addTip(s.t[i], s.tip[i], "live:" + std::to_string(i))) updates.push_back(*u);
        if (const auto c = d.current()) {
            saw_in_progress = true;
            EXPECT_LE(c->end_s, s.t[i]);
            EXPECT_GE(c->frames, 3U);
        }
    }
    EXPECT_TRUE(saw_in_progress);
    ASSERT_EQ(updates.size(), 2U);  // the third hold is still in progress
    ASSERT_TRUE(d.current());
    EXPECT_LT((d.current()->point - Eigen::Vector3d(30, 0.5, 0)).norm(), 0.05);
    if (auto u = d.finish()) updates.push_back(*u);
    ASSERT_EQ(updates.size(), 3U);
    EXPECT_FALSE(d.current());
    EXPECT_EQ(updates[0].index, 0U);
    EXPECT_FALSE(updates[0].merged);
    EXPECT_EQ(updates[1].index, 1U);
    EXPECT_TRUE(updates[2].merged);  // 0.5 mm from the first: the same fiducial
    EXPECT_EQ(updates[2].index, 0U);
    ASSERT_EQ(d.touches().size(), 2U);
    // The first touch takes a little of its approach while the live tolerance is still wide.
    EXPECT_LT((d.touches()[0].point - Eigen::Vector3d(30, 0.25, 0)).norm(), 0.15);
    EXPECT_EQ(d.touches()[0].source.rfind("live:", 0), 0U);
    ASSERT_TRUE(d.jitterMm());
    EXPECT_GT(d.toleranceMm(), 0.0);
    EXPECT_GT(d.windows(), 100U);
}

TEST(TouchDetector, RefusesBadOptionsAndInput) {
    const auto message = [](const TouchOptions& o) {
        try {
            validateTouchOptions(o);
        } catch (const ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_EQ(message({}), "accepted");
    TouchOptions o;
    o.window_s = 0;
    EXPECT_EQ(message(o), "window_s: must be > 0 s (got 0)");
    o = {};
    o.min_duration_s = -1;
    EXPECT_EQ(message(o), "min_duration_s: must be >= 0 s (got -1)");
    o = {};
    o.min_frames = 0;
    EXPECT_EQ(message(o), "min_frames: must be >= 1 (got 0)");
    o = {};
    o.max_motion_mm = -0.5;
    EXPECT_EQ(message(o), "max_motion_mm: must be >= 0 mm (0: from the jitter) (got -0.5)");
    o = {};
    o.jitter_quantile = 1.5;
    EXPECT_EQ(message(o), "jitter_quantile: must be in (0, 1] (got 1.5)");
    o = {};
    o.tolerance_factor = 0;
    EXPECT_EQ(message(o), "tolerance_factor: must be > 0 (got 0)");
    o = {};
    o.min_tolerance_mm = 0;
    EXPECT_EQ(message(o), "min_tolerance_mm: must be > 0 mm (got 0)");
    o = {};
    o.max_tolerance_mm = 0.2;
    EXPECT_EQ(message(o), "max_tolerance_mm: must be >= min_tolerance_mm (0.5 mm) (got 0.2)");
    o = {};
    o.max_gap_s = std::nan("");
    EXPECT_EQ(message(o), "max_gap_s: must be > 0 s (got nan)");
    o = {};
    o.max_drift_mm = 0;
    EXPECT_EQ(message(o), "max_drift_mm: must be > 0 mm (got 0)");
    o = {};
    o.merge_distance_mm = -1;
    EXPECT_EQ(message(o), "merge_distance_mm: must be >= 0 mm (0: no merging) (got -1)");

    EXPECT_THROW(TouchDetector({}, 0.0), ConfigError);
    TouchDetector d;
    d.addTip(1.0, Eigen::Vector3d::Zero());
    try {
        d.addTip(0.5, Eigen::Vector3d::Zero());
        FAIL();
    } catch (const ConfigError& e) {
        EXPECT_EQ(std::string(e.what()), "t_s: timestamp 0.5 s is earlier than the one before (1 s)");
    }
    try {
        d.addTip(2.0, Eigen::Vector3d(0, std::nan(""), 0), "rec.mha:40");
        FAIL();
    } catch (const ConfigError& e) {
        EXPECT_EQ(std::string(e.what()), "rec.mha:40: the tip position is not finite");
    }
    try {
        measureStillJitter(std::vector<double>{0.0, 0.1}, std::vector<Eigen::Vector3d>(2, Eigen::Vector3d::Zero()));
        FAIL();
    } catch (const ConfigError& e) {
        EXPECT_EQ(std::string(e.what()), "window_s: no stillness window in 2 samples over 0.1 s (a window spans 0.5 s "
                                         "and 3 samples, without a gap over 0.25 s)");
    }
    const std::vector<double> two_t = {0.0, 0.1};
    const std::vector<Eigen::Vector3d> two_p = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    EXPECT_THROW(detectTouches(two_t, std::vector<Eigen::Vector3d>(1)), ConfigError);
    // Too short a track for one window has no touch (it is not an error).
    EXPECT_TRUE(detectTouches(two_t, two_p).touches.empty());
}
