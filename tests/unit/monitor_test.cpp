#include <gtest/gtest.h>

#include "trident/kernel/tracking_monitor.hpp"

using namespace trident;
using namespace trident::kernel;

namespace {
TrackingFrame frameAt(SteadyClock::time_point t, std::uint64_t i, ToolStatus s, CameraStatus left) {
    TrackingFrame f;
    f.timestamp = {t, i};
    f.cameras = {{"left", left}, {"middle", CameraStatus::OK}};
    ToolPose p;
    p.name = "probe";
    p.status = s;
    if (isUsable(s)) p.pose = RigidTransform("probe", "tracker");
    f.tools.push_back(p);
    return f;
}
}  // namespace

TEST(TrackingMonitor, PublishesEachStatusChangeOnce) {
    EventBus bus;
    std::vector<Event> events;
    bus.subscribe([&](const Event& e) { events.push_back(e); });
    TrackingMonitor monitor(bus);
    const auto t0 = SteadyClock::now();
    const std::vector<ToolStatus> seq = {ToolStatus::OK, ToolStatus::OK, ToolStatus::MISSING, ToolStatus::MISSING,
                                         ToolStatus::OK};
    for (std::size_t i = 0; i < seq.size(); ++i) {
        const auto cam = i == 3 ? CameraStatus::BLOCKED : CameraStatus::OK;
        monitor.observe(frameAt(t0 + std::chrono::milliseconds(10 * i), i, seq[i], cam));
    }
    int tool_events = 0, camera_events = 0;
    for (const auto& e : events) {
        if (e.type == "tool_status") ++tool_events;
        if (e.type == "camera_status") ++camera_events;
    }
    EXPECT_EQ(tool_events, 3);    // OK, MISSING, OK
    EXPECT_EQ(camera_events, 2);  // left BLOCKED, left OK again (initial OK is not news)
    EXPECT_EQ(monitor.tools(t0 + std::chrono::milliseconds(40)).at("probe").status, ToolStatus::OK);
}

TEST(TrackingMonitor, RateCountsUsablePosesInTheWindow) {
    EventBus bus;
    TrackingMonitor monitor(bus, 1.0);
    const auto t0 = SteadyClock::now();
    // 100 Hz for 2 s, every 4th frame MISSING: 75 usable poses per second.
    for (int i = 0; i < 200; ++i) {
        monitor.observe(frameAt(t0 + std::chrono::milliseconds(10 * i), static_cast<std::uint64_t>(i),
                                i % 4 == 3 ? ToolStatus::MISSING : ToolStatus::OK, CameraStatus::OK));
    }
    EXPECT_NEAR(monitor.tools(t0 + std::chrono::milliseconds(1990)).at("probe").usable_rate_hz, 75.0, 1.0);
    EXPECT_NEAR(monitor.frameRateHz(t0 + std::chrono::milliseconds(1990)), 100.0, 1.0);
}

TEST(TrackingMonitor, RatesFallToZeroWhenFramesStop) {
    EventBus bus;
    TrackingMonitor monitor(bus, 1.0);
    const auto t0 = SteadyClock::now();
    for (int i = 0; i < 100; ++i) {
        monitor.observe(frameAt(t0 + std::chrono::milliseconds(10 * i), static_cast<std::uint64_t>(i), ToolStatus::OK,
                                CameraStatus::OK));
    }
    // Half a window after the last frame, half the frames are still in it; a window later, none.
    const auto half = t0 + std::chrono::milliseconds(1490);
    EXPECT_NEAR(monitor.frameRateHz(half), 50.0, 1.0);
    EXPECT_NEAR(monitor.tools(half).at("probe").usable_rate_hz, 50.0, 1.0);
    const auto later = t0 + std::chrono::milliseconds(2500);
    EXPECT_EQ(monitor.frameRateHz(later), 0.0);
    EXPECT_EQ(monitor.tools(later).at("probe").usable_rate_hz, 0.0);
}

TEST(TrackingMonitor, PublishesStaleOnceAndTheNextPoseAgain) {
    EventBus bus;
    std::vector<Event> events;
    bus.subscribe([&](const Event& e) {
        if (e.type == "tool_status") events.push_back(e);
    });
    TrackingMonitor monitor(bus, 1.0, 0.1);
    const auto t0 = SteadyClock::now();
    monitor.observe(frameAt(t0, 0, ToolStatus::OK, CameraStatus::OK));
    monitor.publishStale(t0 + std::chrono::milliseconds(50));
    ASSERT_EQ(events.size(), 1u);  // the first OK
    monitor.publishStale(t0 + std::chrono::milliseconds(150));
    monitor.publishStale(t0 + std::chrono::milliseconds(250));
    ASSERT_EQ(events.size(), 2u);
    EXPECT_EQ(events[1].severity, Severity::Warning);
    EXPECT_EQ(events[1].message, "tool probe: STALE (no usable pose for 150 ms)");
    monitor.observe(frameAt(t0 + std::chrono::milliseconds(300), 1, ToolStatus::OK, CameraStatus::OK));
    ASSERT_EQ(events.size(), 3u);
    EXPECT_EQ(events[2].message, "tool probe: OK");
    // A tool that is not usable is not STALE: MISSING stays MISSING however old.
    monitor.observe(frameAt(t0 + std::chrono::milliseconds(310), 2, ToolStatus::MISSING, CameraStatus::OK));
    monitor.publishStale(t0 + std::chrono::milliseconds(900));
    ASSERT_EQ(events.size(), 4u);
    EXPECT_EQ(events[3].message, "tool probe: MISSING");
}

TEST(TrackingMonitor, AnOldPoseIsStaleNeverLive) {
    EventBus bus;
    TrackingMonitor monitor(bus, 1.0, 0.1);
    const auto t0 = SteadyClock::now();
    monitor.observe(frameAt(t0, 0, ToolStatus::OK, CameraStatus::OK));
    auto fresh = monitor.tools(t0 + std::chrono::milliseconds(50)).at("probe");
    EXPECT_EQ(fresh.status, ToolStatus::OK);
    EXPECT_TRUE(fresh.pose.has_value());
    auto old = monitor.tools(t0 + std::chrono::milliseconds(150)).at("probe");
    EXPECT_EQ(old.status, ToolStatus::STALE);
    EXPECT_FALSE(old.pose.has_value());
}

TEST(TrackingMonitor, APoseInTheWrongFramesIsNotUsed) {
    EventBus bus;
    std::vector<Event> alarms;
    bus.subscribe([&](const Event& e) {
        if (e.type == "alarm") alarms.push_back(e);
    });
    TrackingMonitor monitor(bus);
    const auto t0 = SteadyClock::now();
    auto f = frameAt(t0, 0, ToolStatus::OK, CameraStatus::OK);
    f.tools[0].pose = RigidTransform("probe", "image");
    monitor.observe(f);
    const auto s = monitor.tools(t0).at("probe");
    EXPECT_EQ(s.status, ToolStatus::BAD_FIT);
    EXPECT_FALSE(s.pose.has_value());
    ASSERT_EQ(alarms.size(), 1u);
    EXPECT_NE(alarms[0].message.find("probe->image"), std::string::npos);
}
