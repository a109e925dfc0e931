#include <gtest/gtest.h>

#include "refusal_of.hpp"

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "trident/instrument_calibration/axis.hpp"
#include "trident/instrument_calibration/drill.hpp"
#include "trident/instrument_calibration/pivot.hpp"
#include "trident/instrument_calibration/pivot_simulator.hpp"
#include "trident/instrument_calibration/refusal.hpp"
#include "trident/instrument_calibration/result_json.hpp"

namespace ic = trident::instrument_calibration;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr double kL1 = 20.0, kL2 = 35.0;  // effective lengths of the short and long ball drills (mm)

Eigen::Isometry3d makePose(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    p.translation() = t;
    return p;
}

// The truth: drill model frame with the drill along +z from the chuck at the origin; a bending
// drill's ball off the axis; the model -> tool transform of the handpiece.
struct Truth {
    Eigen::Isometry3d model_to_tool = makePose(1.1, Eigen::Vector3d(0.3, -0.5, 0.8), Eigen::Vector3d(-8, 5, -140));
    Eigen::Vector3d model_short = Eigen::Vector3d(0, 0, kL1);
    Eigen::Vector3d model_long = Eigen::Vector3d(0, 0, kL2);
    Eigen::Vector3d model_bend = Eigen::Vector3d(8, 0, 25);
    Eigen::Vector3d tool(const Eigen::Vector3d& m) const { return model_to_tool * m; }
    Eigen::Vector3d axis() const { return model_to_tool.linear() * Eigen::Vector3d::UnitZ(); }
    std::vector<Eigen::Vector3d> markers = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(50, 0, 0),
                                            Eigen::Vector3d(0, 70, 0), Eigen::Vector3d(-30, -40, 10)};
};

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b)) * kDeg;
}

double rotationErrorDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return Eigen::AngleAxisd(a.transpose() * b).angle() * kDeg;
}

ic::MarkerSnapshot snapshot(const Truth& t, const Eigen::Isometry3d& pose, const Eigen::Vector3d& tool_tip) {
    ic::MarkerSnapshot s;
    for (const auto& m : t.markers) s.markers.push_back(pose * m);
    s.endpoint_mm = pose * tool_tip;
    return s;
}

using trident::test::refusalOf;

}  // namespace

// --- axis ------------------------------------------------------------------------------------

TEST(Axis, FromToolFrameTipsIsExactAndGivesTheReplacementTip) {
    const Truth t;
    const auto a = ic::calibrateAxis(t.tool(t.model_short), kL1, t.tool(t.model_long), kL2);
    EXPECT_LT((a.axis - t.axis()).norm(), 1e-12);
    EXPECT_NEAR(a.tip_distance_mm, kL2 - kL1, 1e-12);
    EXPECT_NEAR(a.length_mismatch_mm, 0.0, 1e-12);
    EXPECT_TRUE(a.warnings.empty());
    // Eq. 18: any length, including outside [l1, l2].
    for (double l3 : {15.0, 20.0, 28.0, 35.0, 42.0}) {
        EXPECT_LT((ic::replacementDrillTip(a, l3) - t.tool(Eigen::Vector3d(0, 0, l3))).norm(), 1e-12) << l3;
    }
    // Eqs. 13 and 17 for a tool pose.
    const Eigen::Isometry3d pose = makePose(0.4, Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(10, 20, 900));
    EXPECT_LT((ic::axisInWorld(a, pose) - pose.linear() * t.axis()).norm(), 1e-12);
    EXPECT_LT((ic::tipInWorld(a.long_tip_mm, pose) - pose * t.tool(t.model_long)).norm(), 1e-12);
    const auto j = ic::toJson(a);
    EXPECT_DOUBLE_EQ(j["axis"][0].get<double>(), a.axis.x());
    EXPECT_EQ(j["long_length_mm"], kL2);
}

TEST(Axis, FromTwoSimulatedPivotCalibrations) {
    const Truth t;
    ic::PivotOptions robust;
    robust.method = ic::PivotMethod::ROBUST;
    ic::PivotSimulation s;
    s.outlier_fraction = 0.05;
    s.tip_mm = t.tool(t.model_short);
    s.seed = 11;
    const auto short_drill = ic::calibratePivot(ic::simulatePivot(s).poses, robust);
    s.tip_mm = t.tool(t.model_long);
    s.seed = 12;
    const auto long_drill = ic::calibratePivot(ic::simulatePivot(s).poses, robust);
    const auto a = ic::calibrateAxis(short_drill, kL1, long_drill, kL2);
    const double axis_err = angleDeg(a.axis, t.axis());
    const double tip_err = (ic::replacementDrillTip(a, 28.0) - t.tool(Eigen::Vector3d(0, 0, 28))).norm();
    RecordProperty("axis_error_deg", std::to_string(axis_err));
    RecordProperty("replacement_tip_error_mm", std::to_string(tip_err));
    EXPECT_LT(axis_err, 0.2);
    EXPECT_LT(tip_err, 0.05);
    EXPECT_LT(std::abs(a.length_mismatch_mm), 0.05);
}

TEST(Axis, PaperFormulationWithMarkerSnapshots) {
    const Truth t;
    const Eigen::Isometry3d at_t1 = makePose(0.5, Eigen::Vector3d(1, 0.2, 0.1), Eigen::Vector3d(30, -20, 850));
    const Eigen::Isometry3d at_t2 = makePose(-0.8, Eigen::Vector3d(0.1, 1, 0.4), Eigen::Vector3d(-60, 15, 950));
    const auto r = ic::calibrateAxisFromMarkers(snapshot(t, at_t1, t.tool(t.model_short)), kL1,
                                                snapshot(t, at_t2, t.tool(t.model_long)), kL2);
    // Everything in the world frame at t2.
    EXPECT_LT((r.axis.short_tip_mm - at_t2 * t.tool(t.model_short)).norm(), 1e-9);  // P'_t1, eq. 15
    EXPECT_LT((r.axis.long_tip_mm - at_t2 * t.tool(t.model_long)).norm(), 1e-9);
    EXPECT_LT((r.axis.axis - at_t2.linear() * t.axis()).norm(), 1e-9);
    EXPECT_TRUE(r.t1_to_t2.isApprox(at_t2 * at_t1.inverse(), 1e-9));  // eq. 14
    EXPECT_LT(r.fit_fre_mm, 1e-9);
    EXPECT_LT((ic::replacementDrillTip(r.axis, 30.0) - at_t2 * t.tool(Eigen::Vector3d(0, 0, 30))).norm(), 1e-9);
}

TEST(Axis, WarnsOnALengthMismatch) {
    const Truth t;
    const auto a = ic::calibrateAxis(t.tool(t.model_short), kL1, t.tool(t.model_long), kL2 + 2.0);
    EXPECT_NEAR(a.length_mismatch_mm, -2.0, 1e-12);
    ASSERT_EQ(a.warnings.size(), 1u);
}

TEST(Axis, Refusals) {
    const Truth t;
    const Eigen::Vector3d a = t.tool(t.model_short), b = t.tool(t.model_long);
    auto e = refusalOf([&] { ic::calibrateAxis(a, kL2, b, kL1); });
    EXPECT_EQ(e.reason(), ic::RefusalReason::INVALID_INPUT);
    EXPECT_NE(std::string(e.what()).find("0 < l1 < l2"), std::string::npos);
    e = refusalOf([&] { ic::calibrateAxis(a, kL1, a, kL2); });
    EXPECT_NE(std::string(e.what()).find("mm apart"), std::string::npos);
    e = refusalOf([&] { ic::calibrateAxis(a, kL1, Eigen::Vector3d(std::nan(""), 0, 0), kL2); });
    EXPECT_EQ(e.reason(), ic::RefusalReason::NON_FINITE_INPUT);
    ic::MarkerSnapshot s1 = snapshot(t, Eigen::Isometry3d::Identity(), a), s2 = s1;
    s2.markers.resize(2);
    e = refusalOf([&] { ic::calibrateAxisFromMarkers(s1, kL1, s2, kL2); });
    EXPECT_NE(std::string(e.what()).find("eq. 14"), std::string::npos);
    const auto ok = ic::calibrateAxis(a, kL1, b, kL2);
    e = refusalOf([&] { ic::replacementDrillTip(ok, -3.0); });
    EXPECT_EQ(e.reason(), ic::RefusalReason::INVALID_INPUT);
}

// --- drill -----------------------------------------------------------------------------------

TEST(Drill, ThreeBallsRecoverTheTruthExactly) {
    const Truth t;
    const auto d = ic::calibrateDrillThreeBalls({t.model_short, t.model_long, t.model_bend},
                                                {t.tool(t.model_short), t.tool(t.model_long), t.tool(t.model_bend)});
    EXPECT_TRUE(d.drill_model_to_tool.isApprox(t.model_to_tool, 1e-12));
    EXPECT_LT(d.fre_mm, 1e-9);
    EXPECT_FALSE(d.artificial_third_point);
    const Eigen::Isometry3d pose = makePose(0.3, Eigen::Vector3d(0, 1, 1), Eigen::Vector3d(5, 5, 700));
    const Eigen::Vector3d p(1, 2, 3);
    EXPECT_LT((ic::drillModelPointInWorld(d, p, pose) - pose * (t.model_to_tool * p)).norm(), 1e-9);  // eq. 20
    const auto j = ic::toJson(d);
    EXPECT_EQ(j["drill_model_to_tool"].size(), 16u);
    EXPECT_DOUBLE_EQ(j["drill_model_to_tool"][3].get<double>(), d.drill_model_to_tool.translation().x());
}

TEST(Drill, TwoBallsRecoverAxisAndTipsAndTheMinimalRotation) {
    const Truth t;
    const auto d = ic::calibrateDrillTwoBalls(t.model_short, t.model_long, t.tool(t.model_short), t.tool(t.model_long));
    EXPECT_TRUE(d.artificial_third_point);
    EXPECT_LT(d.fre_mm, 1e-9);
    // The endpoints and the axis are those of the truth...
    EXPECT_LT((d.drill_model_to_tool * t.model_short - t.tool(t.model_short)).norm(), 1e-9);
    EXPECT_LT((d.drill_model_to_tool * t.model_long - t.tool(t.model_long)).norm(), 1e-9);
    EXPECT_LT((d.drill_model_to_tool.linear() * Eigen::Vector3d::UnitZ() - t.axis()).norm(), 1e-12);
    // ...and the rest differs from the truth by a roll about the drill axis only.
    const Eigen::Isometry3d roll = d.drill_model_to_tool.inverse() * t.model_to_tool;
    EXPECT_LT((roll * t.model_short - t.model_short).norm(), 1e-9);
    EXPECT_LT((roll.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);

    // When the truth has that roll (the minimal rotation from the model axis onto the tool axis),
    // the transform is recovered entirely.
    Truth minimal;
    minimal.model_to_tool.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), t.axis()).toRotationMatrix();
    const auto m = ic::calibrateDrillTwoBalls(minimal.model_short, minimal.model_long, minimal.tool(minimal.model_short),
                                              minimal.tool(minimal.model_long));
    EXPECT_TRUE(m.drill_model_to_tool.isApprox(minimal.model_to_tool, 1e-12));

    // Parallel and antiparallel axes (v1 x v2 = 0) still work.
    for (double angle : {0.0, std::numbers::pi}) {
        Truth p;
        p.model_to_tool = makePose(angle, Eigen::Vector3d::UnitX(), Eigen::Vector3d(1, 2, 3));
        const auto r = ic::calibrateDrillTwoBalls(p.model_short, p.model_long, p.tool(p.model_short), p.tool(p.model_long));
        EXPECT_LT((r.drill_model_to_tool * p.model_short - p.tool(p.model_short)).norm(), 1e-9) << angle;
        EXPECT_LT((r.drill_model_to_tool * p.model_long - p.tool(p.model_long)).norm(), 1e-9) << angle;
    }
    // From an axis calibration.
    const auto a = ic::calibrateAxis(t.tool(t.model_short), kL1, t.tool(t.model_long), kL2);
    EXPECT_TRUE(ic::calibrateDrillTwoBalls(t.model_short, t.model_long, a).drill_model_to_tool.isApprox(d.drill_model_to_tool, 1e-12));
}

TEST(Drill, BothVariantsAreCloseWithNoise) {
    const Truth t;
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n(0.0, 0.02);  // tip noise of a pivot calibration (mm, per axis)
    auto noisy = [&](const Eigen::Vector3d& p) { return Eigen::Vector3d(p + Eigen::Vector3d(n(rng), n(rng), n(rng))); };
    double worst_three_rot = 0.0, worst_three_pt = 0.0, worst_two_axis = 0.0, worst_two_pt = 0.0;
    for (int k = 0; k < 20; ++k) {
        const auto three = ic::calibrateDrillThreeBalls(
            {t.model_short, t.model_long, t.model_bend},
            {noisy(t.tool(t.model_short)), noisy(t.tool(t.model_long)), noisy(t.tool(t.model_bend))});
        worst_three_rot = std::max(worst_three_rot, rotationErrorDeg(three.drill_model_to_tool.linear(), t.model_to_tool.linear()));
        worst_three_pt = std::max(worst_three_pt, (three.drill_model_to_tool * t.model_long - t.tool(t.model_long)).norm());
        const auto two = ic::calibrateDrillTwoBalls(t.model_short, t.model_long, noisy(t.tool(t.model_short)),
                                                    noisy(t.tool(t.model_long)));
        worst_two_axis = std::max(worst_two_axis, angleDeg(two.drill_model_to_tool.linear() * Eigen::Vector3d::UnitZ(), t.axis()));
        worst_two_pt = std::max(worst_two_pt, (two.drill_model_to_tool * t.model_long - t.tool(t.model_long)).norm());
    }
    RecordProperty("three_ball_worst_rotation_error_deg", std::to_string(worst_three_rot));
    RecordProperty("two_ball_worst_axis_error_deg", std::to_string(worst_two_axis));
    EXPECT_LT(worst_three_rot, 1.0);
    EXPECT_LT(worst_three_pt, 0.1);
    EXPECT_LT(worst_two_axis, 0.5);
    EXPECT_LT(worst_two_pt, 0.1);
}

TEST(Drill, PaperFormulationWithMarkerSnapshots) {
    const Truth t;
    const Eigen::Isometry3d p1 = makePose(0.5, Eigen::Vector3d(1, 0.2, 0.1), Eigen::Vector3d(30, -20, 850));
    const Eigen::Isometry3d p2 = makePose(-0.8, Eigen::Vector3d(0.1, 1, 0.4), Eigen::Vector3d(-60, 15, 950));
    const Eigen::Isometry3d p3 = makePose(0.2, Eigen::Vector3d(0.7, -1, 0.4), Eigen::Vector3d(10, 80, 780));
    const auto d = ic::calibrateDrillFromMarkers(
        {t.model_short, t.model_long, t.model_bend},
        {snapshot(t, p1, t.tool(t.model_short)), snapshot(t, p2, t.tool(t.model_long)), snapshot(t, p3, t.tool(t.model_bend))});
    // Drill model -> world at t2.
    EXPECT_TRUE(d.drill_model_to_tool.isApprox(p2 * t.model_to_tool, 1e-9));
}

TEST(Drill, Refusals) {
    const Truth t;
    // A "bending" drill on the axis: the three endpoints are collinear.
    auto e = refusalOf([&] {
        ic::calibrateDrillThreeBalls({t.model_short, t.model_long, Eigen::Vector3d(0, 0, 27)},
                                     {t.tool(t.model_short), t.tool(t.model_long), t.tool(Eigen::Vector3d(0, 0, 27))});
    });
    EXPECT_EQ(e.reason(), ic::RefusalReason::INVALID_INPUT);
    EXPECT_NE(std::string(e.what()).find("off the axis"), std::string::npos);
    e = refusalOf([&] { ic::calibrateDrillTwoBalls(t.model_short, t.model_short, t.tool(t.model_short), t.tool(t.model_long)); });
    EXPECT_EQ(e.reason(), ic::RefusalReason::INVALID_INPUT);
    e = refusalOf([&] {
        ic::calibrateDrillThreeBalls({t.model_short, t.model_long, t.model_bend},
                                     {t.tool(t.model_short), Eigen::Vector3d(0, std::nan(""), 0), t.tool(t.model_bend)});
    });
    EXPECT_EQ(e.reason(), ic::RefusalReason::NON_FINITE_INPUT);
}
