// The navigation engine over real plugins: the simulator site with its sinks (an OpenIGTLink client
// receives the poses with their status, a PLUS recording is finished at shutdown), a tracker plugin that
// throws (an alarm and a stopped tracker, never a crash), a sink that throws (dropped, tracking goes on),
// and a session log written by the engine that `trident replay` reproduces with no differing value.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "../../unit/test_files.hpp"
#include "wait_for.hpp"
#include "../cli_run.hpp"
#include "trident/igt/client.hpp"
#include "trident/kernel/session.hpp"
#include "trident/kernel/site_config.hpp"
#include "trident/navigation/session_log.hpp"
#include "trident/navigation_engine/engine.hpp"

using namespace std::chrono_literals;
using nlohmann::json;
using namespace trident;
using trident::test::waitFor;
using navigation_engine::NavigationEngine;

namespace {

const std::filesystem::path kSource = TRIDENT_SOURCE_DIR;

// resources/sites/simulator.json, with absolute tool paths, the build's plugin folders, a log folder in
// `dir`, and `changes` merged over it.
kernel::SiteConfig simulatorSite(const test::TempDir& dir, const json& changes = json::object()) {
    std::ifstream in(kSource / "resources" / "sites" / "simulator.json");
    json site = json::parse(in);
    for (auto& t : site["tools"]) t = (kSource / "resources" / "sites" / t.get<std::string>()).lexically_normal().string();
    site["plugins"] = {{"dirs", {TRIDENT_PLUGIN_DIR, TRIDENT_ENGINE_FIXTURE_DIR}}};
    site["logging"] = {{"dir", (dir.path() / "logs").string()}};
    site.merge_patch(changes);
    return kernel::loadSiteConfig(dir.write("site.json", site.dump(2)));
}

bool hasAlarm(const navigation_engine::Snapshot& s, const std::string& text) {
    for (const auto& e : s.alarms) {
        if (e.message.find(text) != std::string::npos) return true;
    }
    return false;
}

// The port of an openigtlink_server sink from its status line ("OpenIGTLink 127.0.0.1:PORT: ...").
std::uint16_t igtPort(const NavigationEngine& engine) {
    std::uint16_t port = 0;
    waitFor([&] {
        for (const auto& s : engine.snapshot()->sinks) {
            const std::string prefix = "OpenIGTLink 127.0.0.1:";
            if (s.plugin == "openigtlink_server" && s.status_line.rfind(prefix, 0) == 0) {
                port = static_cast<std::uint16_t>(std::stoi(s.status_line.substr(prefix.size())));
            }
        }
        return port != 0;
    });
    return port;
}

InstrumentModel handpiece(const kernel::SiteConfig& site) {
    for (const auto& t : site.tools) {
        if (t.name != "handpiece") continue;
        InstrumentModel m;
        m.name = "handpiece";
        m.tool = "handpiece";
        m.tip_mm = *t.tip;
        m.axis = *t.axis;
        m.drill_model_to_tool = RigidTransform(frames::kDrillModel, "handpiece");
        return m;
    }
    throw std::runtime_error("no handpiece");
}

}  // namespace

TEST(NavigationEngine, StreamsTheSimulatorSiteToEverySinkWithStatus) {
    test::TempDir dir;
    const auto site = simulatorSite(dir, {{"sinks", json::array({{{"plugin", "openigtlink_server"}, {"params", {{"port", 0}}}},
                                                                  {{"plugin", "plus_recorder"},
                                                                   {"params", {{"file", "rec.mha"}}}}})}});
    kernel::Session session(site);
    NavigationEngine engine(session);
    const auto started = engine.start();
    ASSERT_TRUE(started.tracker_started) << started.error;
    EXPECT_TRUE(started.sink_failures.empty());
    const auto port = igtPort(engine);
    ASSERT_NE(port, 0);
    igt::Client client;
    client.connect("127.0.0.1", port, 2000ms);
    bool pose = false, status = false;
    for (int i = 0; i < 500 && !(pose && status); ++i) {
        const auto msg = client.receive(2000ms);
        ASSERT_TRUE(msg);
        if (msg->type == "TRANSFORM" && msg->device == "handpieceToTracker") {
            pose = msg->transform.has_value() && msg->meta.count("TransformStatus") > 0;
        }
        status = status || (msg->type == "STATUS" && msg->device == "handpieceToTracker" && msg->status &&
                            msg->status->error_name == "OK");
    }
    EXPECT_TRUE(pose);
    EXPECT_TRUE(status);

    // The sink status lines are refreshed every 200 ms.
    ASSERT_TRUE(waitFor([&] {
        const auto s = engine.snapshot();
        return s->monitor->frames() > 10 && s->sinks[0].status_line.find(": 1 client,") != std::string::npos;
    })) << engine.snapshot()->sinks[0].status_line;
    const auto s = engine.snapshot();
    EXPECT_TRUE(s->running);
    EXPECT_DOUBLE_EQ(s->nominal_rate_hz, 60.0);
    const auto tools = s->monitor->tools(SteadyClock::now());
    ASSERT_EQ(tools.count("handpiece"), 1u);
    EXPECT_TRUE(isUsable(tools.at("handpiece").status));
    ASSERT_EQ(s->sinks.size(), 2u);
    for (const auto& k : s->sinks) EXPECT_TRUE(k.running) << k.plugin << ": " << k.error;
    EXPECT_NE(s->sinks[1].status_line.find("frames"), std::string::npos) << s->sinks[1].status_line;

    // Later than the stale limit, the same snapshot shows no live pose (one rule: the monitor's).
    const auto later = s->monitor->tools(SteadyClock::now() + 500ms);
    EXPECT_EQ(later.at("handpiece").status, ToolStatus::STALE);
    EXPECT_FALSE(later.at("handpiece").pose.has_value());

    engine.shutdown();
    EXPECT_FALSE(engine.snapshot()->running);
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "rec.mha"));
    EXPECT_GT(std::filesystem::file_size(dir.path() / "rec.mha"), 1000u);
}

TEST(NavigationEngine, ATrackerPluginThatThrowsIsAnAlarmAndAStoppedTrackerNotACrash) {
    test::TempDir dir;
    const auto site = simulatorSite(dir, {{"tracker", {{"plugin", "engine_fixture"}, {"params", nullptr}}}});
    kernel::Session session(site);
    NavigationEngine engine(session);
    ASSERT_TRUE(engine.start().tracker_started);
    ASSERT_TRUE(waitFor([&] { return !engine.running(); }));
    const auto s = engine.snapshot();
    EXPECT_FALSE(s->running);
    EXPECT_TRUE(s->tracker_failed);
    EXPECT_EQ(s->tracker_error, "tracker frame failed: fixture: the cable was cut");
    EXPECT_EQ(s->monitor->frames(), 5u);
    EXPECT_TRUE(hasAlarm(*s, "tracker frame failed: fixture: the cable was cut"));
    // A reconnect opens the tracker again.
    ASSERT_TRUE(engine.start().tracker_started);
    ASSERT_TRUE(waitFor([&] { return !engine.running(); }));
    EXPECT_EQ(engine.snapshot()->monitor->frames(), 5u);
}

TEST(NavigationEngine, ATrackerThatBlocksInNextFrameIsReportedStalledWithinTheStaleLimit) {
    test::TempDir dir;
    const auto site = simulatorSite(dir, {{"tracker", {{"plugin", "stalling_fixture"}, {"params", nullptr}}}});
    kernel::Session session(site);
    NavigationEngine engine(session);
    ASSERT_TRUE(engine.start().tracker_started);
    // Navigating (the fixture's frames hold no tools: the guidance is INVALID, but there is guidance to show).
    navigation::NavigatorOptions o;
    o.stale_after_ms = engine.options().stale_after_ms;
    const Eigen::Vector3d entry(0.0, 0.0, 0.0);
    engine.setNavigation(std::make_unique<navigation::Navigator>(
                             handpiece(site), RigidTransform(frames::kReference, frames::kImage),
                             navigation::PlannedAxis{entry, entry + Eigen::Vector3d(0, 0, 8)}, o, &session.events()),
                         {});
    const double stale_ms = site.safety.stale_after_ms;

    // The rule: a running loop silent for longer than the stale limit is stalled, and not before.
    ASSERT_TRUE(waitFor([&] { return engine.snapshot()->frame.has_value(); }));
    const auto early = engine.snapshot();
    const auto at = [&](double ms) { return early->published + std::chrono::microseconds(static_cast<long>(ms * 1000)); };
    EXPECT_FALSE(early->stalledAt(at(stale_ms - 1.0)));
    ASSERT_TRUE(early->stalledAt(at(stale_ms + 1.0)));
    EXPECT_EQ(early->stalledAt(at(stale_ms + 1.0))->rfind("tracker stalled: no answer from the tracking loop for ", 0), 0u);

    // The twentieth nextFrame blocks for 1.5 s: every view that asks sees the stall, the guidance is not live.
    ASSERT_TRUE(waitFor([&] { return engine.snapshot()->stalledAt(SteadyClock::now()).has_value(); }));
    const auto now = SteadyClock::now();
    const auto stalled = engine.snapshot();
    EXPECT_TRUE(stalled->running);
    EXPECT_EQ(stalled->trackerProblemAt(now).rfind("tracker stalled", 0), 0u) << stalled->trackerProblemAt(now);
    const auto guidance = stalled->guidanceAt(now);
    ASSERT_TRUE(guidance);
    EXPECT_EQ(guidance->state, navigation::GuidanceState::INVALID);
    EXPECT_EQ(guidance->reason.rfind("tracker stalled", 0), 0u) << guidance->reason;
    EXPECT_LE(stalled->processed, 21u);

    // When the call returns, frames flow again and the stall is over.
    ASSERT_TRUE(waitFor([&] { return engine.snapshot()->processed > 30; }, 5s));
    const auto after = engine.snapshot();
    EXPECT_FALSE(after->stalledAt(after->published));
    EXPECT_TRUE(after->tracker_error.empty());
    engine.shutdown();
}

TEST(NavigationEngine, StopReturnsWhenTheTrackerNeverReturnsFromNextFrame) {
    test::TempDir dir;
    const auto site = simulatorSite(
        dir, {{"tracker", {{"plugin", "stalling_fixture"}, {"params", {{"block_at", 5}, {"block_ms", 0}}}}}});
    auto session = std::make_unique<kernel::Session>(site);
    auto engine = std::make_unique<NavigationEngine>(*session);
    ASSERT_TRUE(engine->start().tracker_started);
    ASSERT_TRUE(waitFor([&] { return engine->snapshot()->stalledAt(SteadyClock::now()).has_value(); }));

    // stop() gives up on the stuck call after stop_timeout: the engine is stopped and says why.
    engine->stop();
    const auto stopped = engine->snapshot();
    EXPECT_FALSE(stopped->running);
    EXPECT_TRUE(stopped->tracker_failed);
    const std::string expected = "tracker did not return from nextFrame within " +
                                 std::to_string(engine->options().stop_timeout.count()) + " ms of stop; it was left behind";
    EXPECT_EQ(stopped->tracker_error, expected);
    EXPECT_TRUE(hasAlarm(*stopped, expected));
    EXPECT_FALSE(stopped->stalledAt(SteadyClock::now() + 10s)) << "a stopped engine is not stalled";

    // A restart gets a new tracker: frames flow until it, too, gets stuck.
    ASSERT_TRUE(engine->start().tracker_started);
    EXPECT_TRUE(engine->snapshot()->tracker_error.empty());
    ASSERT_TRUE(waitFor([&] { return engine->snapshot()->processed >= 5; }));

    // The engine and the session go while both threads are still inside the plugin: no crash, no wait.
    engine.reset();
    session.reset();
}

TEST(NavigationEngine, ASinkThatThrowsIsDroppedAndTrackingGoesOn) {
    test::TempDir dir;
    const auto site = simulatorSite(dir, {{"sinks", json::array({{{"plugin", "engine_fixture"}},
                                                                  {{"plugin", "plus_recorder"},
                                                                   {"params", {{"file", "rec.mha"}}}}})}});
    kernel::Session session(site);
    NavigationEngine engine(session);
    ASSERT_TRUE(engine.start().tracker_started);
    ASSERT_TRUE(waitFor([&] { return engine.snapshot()->monitor->frames() > 30; }));
    const auto s = engine.snapshot();
    EXPECT_TRUE(s->running);
    ASSERT_EQ(s->sinks.size(), 2u);
    EXPECT_FALSE(s->sinks[0].running);
    EXPECT_EQ(s->sinks[0].error, "fixture: the network is gone");
    EXPECT_TRUE(s->sinks[1].running);
    EXPECT_TRUE(hasAlarm(*s, "sink 'engine_fixture' failed and was stopped: fixture: the network is gone"));
    EXPECT_FALSE(s->tracker_failed);
}

TEST(NavigationEngine, ItsSessionLogReplaysWithNoDifferingValue) {
    test::TempDir dir;
    const auto site = simulatorSite(dir);
    kernel::Session session(site);
    NavigationEngine engine(session);
    ASSERT_TRUE(engine.start().tracker_started);
    ASSERT_TRUE(waitFor([&] { return engine.snapshot()->frame.has_value(); }));
    // The plan: the handpiece's pivot (its tip) as the entry, in the image = the reference frame.
    Eigen::Isometry3d ref = Eigen::Isometry3d::Identity();
    for (const auto& t : engine.snapshot()->frame->tools) {
        if (t.name == "reference") ref = t.pose->matrix();
    }
    const Eigen::Vector3d entry = ref.inverse() * Eigen::Vector3d(0.0, 20.0, 900.0);
    navigation::NavigatorOptions o;
    o.stale_after_ms = engine.options().stale_after_ms;
    const auto log = navigation_engine::newSessionLogPath(dir.path());
    EXPECT_EQ(log.filename().string().rfind("navigation-", 0), 0u) << log;
    EXPECT_EQ(log.extension(), ".jsonl");
    engine.setNavigation(std::make_unique<navigation::Navigator>(
                             handpiece(site), RigidTransform(frames::kReference, frames::kImage),
                             navigation::PlannedAxis{entry, entry + Eigen::Vector3d(0, 0, 8)}, o, &session.events()),
                         log);
    EXPECT_TRUE(engine.navigating());
    ASSERT_TRUE(waitFor([&] { return engine.snapshot()->navigation_summary.total() >= 60; }));
    const auto shown = engine.snapshot();
    const auto g = shown->guidanceAt(shown->published);
    ASSERT_TRUE(g.has_value());
    EXPECT_EQ(g->state, navigation::GuidanceState::VALID) << g->reason;
    ASSERT_TRUE(g->guidance.has_value());
    EXPECT_LT(g->guidance->entry_distance_mm, 0.5);
    // Older than the stale limit, from a loop that still runs (it published just now): INVALID, with the
    // reason and without the numbers.
    navigation_engine::Snapshot later = *shown;
    later.published = shown->navigation->timestamp.time + 300ms;
    const auto stale = later.guidanceAt(later.published);
    EXPECT_EQ(stale->state, navigation::GuidanceState::INVALID);
    EXPECT_EQ(stale->reason, "no new frame for 300 ms");
    EXPECT_FALSE(stale->guidance.has_value());
    // The same snapshot seen 300 ms on: the loop has been silent that long, it is stalled.
    EXPECT_EQ(shown->guidanceAt(shown->published + 300ms)->reason.rfind("tracker stalled", 0), 0u);
    // A second log in the same second does not overwrite the first.
    EXPECT_NE(navigation_engine::newSessionLogPath(dir.path()), log);

    engine.stop();
    const auto summary = engine.clearNavigation();
    EXPECT_FALSE(engine.navigating());
    EXPECT_EQ(summary.session_log, log);
    EXPECT_EQ(summary.frames.at(navigation::GuidanceState::VALID), summary.total());

    const auto replayed = navigation::replay(navigation::readSessionLog(log));
    EXPECT_EQ(replayed.frames, summary.total());
    EXPECT_EQ(replayed.mismatches, 0);
    const auto cli = test::runStdout("replay " + log.string() + " --json");
    ASSERT_EQ(cli.code, 0) << cli.out;
    const auto j = json::parse(cli.out);
    EXPECT_EQ(j.at("mismatches"), 0);
    EXPECT_EQ(j.at("frames"), summary.total());
}

TEST(NavigationEngine, WithoutATrackerTheSnapshotSaysWhy) {
    test::TempDir dir;
    const auto site = simulatorSite(dir, {{"tracker", {{"plugin", "no_such_tracker"}}}});
    kernel::Session session(site);
    NavigationEngine engine(session);
    const auto started = engine.start();
    EXPECT_FALSE(started.tracker_started);
    EXPECT_FALSE(started.bad_config);
    EXPECT_NE(started.error.find("no_such_tracker"), std::string::npos) << started.error;
    const auto s = engine.snapshot();
    EXPECT_FALSE(s->running);
    EXPECT_EQ(s->tracker_error, started.error);
    EXPECT_TRUE(hasAlarm(*s, "no_such_tracker"));
    EXPECT_DOUBLE_EQ(s->monitor->frameRateHz(SteadyClock::now()), 0.0);
}
