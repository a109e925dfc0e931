#include <gtest/gtest.h>

#include <cmath>

#include "nav_fixture.hpp"

using namespace trident;
using namespace trident::navigation;
using namespace trident::navigation::test;

namespace {

bool hasAlarm(const NavigationFrame& f, const std::string& name) {
    for (const auto& a : f.alarms) {
        if (a.name == name) return true;
    }
    return false;
}

// The planned entry in the reference frame is (0, 0, 0), the apex (0, 0, 10).
const Eigen::Vector3d kDown = Eigen::Vector3d::UnitZ();

}  // namespace

TEST(Navigator, GuidanceInTheImageFrame) {
    Navigator nav(drill(), registration(), plan());
    const auto f = nav.update(frameWithTip({1.5, 0, 4}, kDown));
    ASSERT_EQ(f.state, GuidanceState::VALID) << f.reason;
    ASSERT_TRUE(f.guidance);
    EXPECT_NEAR(f.guidance->lateral_mm, 1.5, 1e-9);
    EXPECT_NEAR(f.guidance->depth_mm, 4.0, 1e-9);
    EXPECT_NEAR(f.guidance->depth_to_apex_mm, 6.0, 1e-9);
    EXPECT_NEAR(f.guidance->angle_deg, 0.0, 1e-6);
    EXPECT_NEAR((f.guidance->tip_mm - Eigen::Vector3d(11.5, 20, 34)).norm(), 0.0, 1e-9);
    EXPECT_TRUE(f.alarms.empty());
}

TEST(Navigator, HeadMovementIsCompensatedThroughTheReference) {
    Navigator nav(drill(), registration(), plan());
    const Eigen::Vector3d tip(0.7, -0.4, 3.0), axis(0.1, 0.05, 1.0);
    const auto a = nav.update(frameWithTip(tip, axis));
    Eigen::Isometry3d moved = Eigen::Isometry3d::Identity();
    moved.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    moved.translation() = Eigen::Vector3d(25, 8, -12);
    const auto b = nav.update(frameWithTip(tip, axis, moved * referencePose()));
    ASSERT_TRUE(a.guidance && b.guidance);
    EXPECT_NEAR(a.guidance->lateral_mm, b.guidance->lateral_mm, 1e-9);
    EXPECT_NEAR(a.guidance->angle_deg, b.guidance->angle_deg, 1e-9);
    EXPECT_NEAR(a.guidance->depth_mm, b.guidance->depth_mm, 1e-9);
    EXPECT_GT(a.guidance->angle_deg, 3.0);  // the axis is tilted: the test compares non-trivial values
}

TEST(Navigator, CameraBlockedIsDegradedAndGoesOn) {
    kernel::EventBus bus;
    std::vector<kernel::Event> events;
    bus.subscribe([&](const kernel::Event& e) { events.push_back(e); });
    Navigator nav(drill(), registration(), plan(), {}, &bus);
    auto frame = frameWithTip({0, 0, 2}, kDown, referencePose(), ToolStatus::DEGRADED, ToolStatus::DEGRADED);
    frame.cameras["right"] = CameraStatus::BLOCKED;
    const auto f = nav.update(frame);
    EXPECT_EQ(f.state, GuidanceState::DEGRADED);
    ASSERT_TRUE(f.guidance);
    EXPECT_NEAR(f.guidance->depth_mm, 2.0, 1e-9);
    EXPECT_TRUE(hasAlarm(f, "camera_right"));
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].source, "camera_right");
    nav.update(frame);  // still blocked: no second event
    EXPECT_EQ(events.size(), 1u);
    nav.update(frameWithTip({0, 0, 2}, kDown));  // cleared
    ASSERT_EQ(events.size(), 2u);
    EXPECT_EQ(events[1].type, "alarm_cleared");
}

TEST(Navigator, MissingInstrumentOrReferenceIsInvalidNeverFrozen) {
    Navigator nav(drill(), registration(), plan());
    ASSERT_EQ(nav.update(frameWithTip({0, 0, 2}, kDown)).state, GuidanceState::VALID);
    auto no_hp = frameWithTip({0, 0, 2}, kDown);
    no_hp.tools[0].status = ToolStatus::MISSING;
    no_hp.tools[0].pose.reset();
    const auto a = nav.update(no_hp);
    EXPECT_EQ(a.state, GuidanceState::INVALID);
    EXPECT_FALSE(a.guidance);  // no value carried over from the last good frame
    EXPECT_TRUE(hasAlarm(a, "instrument_missing"));
    auto no_ref = frameWithTip({0, 0, 2}, kDown);
    no_ref.tools.pop_back();
    const auto b = nav.update(no_ref);
    EXPECT_EQ(b.state, GuidanceState::INVALID);
    EXPECT_TRUE(hasAlarm(b, "reference_missing"));
    EXPECT_NE(b.reason.find("reference missing"), std::string::npos);
}

TEST(Navigator, PoorlyFittedPoseIsComputedButInvalid) {
    Navigator nav(drill(), registration(), plan());
    const auto f = nav.update(frameWithTip({0, 0, 2}, kDown, referencePose(), ToolStatus::BAD_FIT));
    EXPECT_EQ(f.state, GuidanceState::INVALID);
    EXPECT_TRUE(f.guidance);
    EXPECT_NE(f.reason.find("BAD_FIT"), std::string::npos);
}

TEST(Navigator, StaleAfterTheLimit) {
    Navigator nav(drill(), registration(), plan());
    const auto frame = frameWithTip({0, 0, 2}, kDown);
    EXPECT_EQ(nav.update(frame, frame.timestamp.time + std::chrono::milliseconds(60)).state, GuidanceState::VALID);
    const auto f = nav.update(frame, frame.timestamp.time + std::chrono::milliseconds(140));
    EXPECT_EQ(f.state, GuidanceState::INVALID);
    EXPECT_TRUE(hasAlarm(f, "stale"));
}

TEST(Navigator, ApexAlarmWithinOneMillimetre) {
    Navigator nav(drill(), registration(), plan());
    EXPECT_FALSE(hasAlarm(nav.update(frameWithTip({0, 0, 8.5}, kDown)), "apex_near"));
    EXPECT_TRUE(hasAlarm(nav.update(frameWithTip({0, 0, 9.2}, kDown)), "apex_near"));
    const auto past = nav.update(frameWithTip({0, 0, 10.4}, kDown));
    ASSERT_TRUE(hasAlarm(past, "apex_near"));
    EXPECT_NE(past.alarms.back().message.find("past"), std::string::npos);
}

TEST(Navigator, NerveMarginAlongTheDrillPath) {
    NavigatorOptions o;
    o.nerve_canal_radius_mm = 1.0;
    o.implant_radius_mm = 2.0;
    o.nerve_margin_mm = 2.0;
    // Canal 4.5 mm beside the planned axis near its apex (image frame): clearance 4.5 - 1 - 2 = 1.5 mm < 2 mm.
    o.nerve_canal_mm = {{14.5, 10, 38}, {14.5, 30, 38}};
    Navigator near(drill(), registration(), plan(), o);
    EXPECT_TRUE(hasAlarm(near.update(frameWithTip({0, 0, 1}, kDown)), "nerve_margin"));
    o.nerve_canal_mm = {{16, 10, 38}, {16, 30, 38}};  // 6 - 3 = 3 mm: clear
    Navigator clear(drill(), registration(), plan(), o);
    EXPECT_FALSE(hasAlarm(clear.update(frameWithTip({0, 0, 1}, kDown)), "nerve_margin"));
    // Tilting the drill towards the canal brings its path within the margin.
    EXPECT_TRUE(hasAlarm(clear.update(frameWithTip({0, 0, 1}, {0.35, 0, 1})), "nerve_margin"));
}

TEST(Navigator, RefusesAWrongRegistrationFrame) {
    EXPECT_THROW(Navigator(drill(), RigidTransform(frames::kTracker, frames::kImage), plan()), FrameMismatchError);
    EXPECT_THROW(Navigator(drill(), registration(), PlannedAxis{{1, 1, 1}, {1, 1, 1}}), ConfigError);
}
