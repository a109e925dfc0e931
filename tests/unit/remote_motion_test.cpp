#include <gtest/gtest.h>

#include "trident/simulation/pose_simulator.hpp"
#include "trident/simulation/remote.hpp"

using namespace trident;
using namespace trident::simulation;

namespace {

std::vector<ToolDefinition> remoteTools() {
    ToolDefinition probe;
    probe.name = "probe";
    probe.markers = {{0, 0, 0}, {50, 0, 0}, {0, 40, 0}};
    probe.tip = Eigen::Vector3d(0, 0, -120);
    ToolDefinition ref;
    ref.name = "reference";
    ref.markers = {{0, 0, 0}, {52, 0, 0}, {0, 71, 0}, {41, 58, 12}};
    return {probe, ref};
}

PluginConfig remoteParams(const std::string& json) { return {json, "site.json", "/tracker/params", {}, {}}; }

std::string remoteSite(const std::string& channel) {
    return R"({"rate_hz": 100, "realtime": false, "noise": {"position_mm": 0, "rotation_deg": 0}, "remote": ")" +
           channel + R"(", "motions": [
      {"tool": "probe", "type": "remote", "position": [1, 2, 900], "rotation_deg": [180, 0, 0]},
      {"tool": "reference", "type": "static", "position": [40, 80, 880]}]})";
}

}  // namespace

TEST(RemoteMotion, HoldsItsInitialPoseUntilSomethingIsPlayed) {
    PoseSimulator sim(parsePoseSimulatorSettings(remoteParams(remoteSite("t-initial")), remoteTools()));
    for (std::uint64_t i : {0u, 10u, 500u}) {
        EXPECT_LT((sim.truth("probe", i).translation() - Eigen::Vector3d(1, 2, 900)).norm(), 1e-12);
    }
}

TEST(RemoteMotion, APlayedMotionStartsAtTheNextPoseAndCanBeCleared) {
    PoseSimulator sim(parsePoseSimulatorSettings(remoteParams(remoteSite("t-play")), remoteTools()));
    auto channel = remoteChannel("t-play");
    EXPECT_EQ(sim.settings().remote, channel);
    const Eigen::Vector3d entry(0, 0, 880), dir(0, 0, 1), tip(0, 0, -120);
    channel->play("probe", makeDrill(entry, dir, tip, Eigen::Matrix3d::Identity(), 10.0, 10.0));
    EXPECT_EQ(channel->plays(), 1u);
    // First pose after play() is at frame 300 (t = 3 s): the drill's time 0, tip on the entry.
    Eigen::Isometry3d p = sim.truth("probe", 300);
    EXPECT_LT((p * tip - entry).norm(), 1e-9);
    p = sim.truth("probe", 350);  // 0.5 s later: 5 mm deep
    EXPECT_LT((p * tip - (entry + 5.0 * dir)).norm(), 1e-9);
    channel->clear("probe");
    EXPECT_LT((sim.truth("probe", 400).translation() - Eigen::Vector3d(1, 2, 900)).norm(), 1e-12);
}

TEST(RemoteMotion, BlockedCamerasAreReportedAndLeftOutOfThePoses) {
    PoseSimulator sim(parsePoseSimulatorSettings(remoteParams(remoteSite("t-block")), remoteTools()));
    auto channel = remoteChannel("t-block");
    auto f = sim.frame(1);
    EXPECT_EQ(f.cameras.at("right"), CameraStatus::OK);
    ASSERT_EQ(f.tools.size(), 2u);
    EXPECT_EQ(f.tools[0].status, ToolStatus::OK);

    channel->setBlocked("right", true);
    f = sim.frame(2);
    EXPECT_EQ(f.cameras.at("right"), CameraStatus::BLOCKED);
    EXPECT_EQ(f.cameras.at("left"), CameraStatus::OK);
    for (const auto& t : f.tools) {
        EXPECT_EQ(t.status, ToolStatus::DEGRADED);
        ASSERT_TRUE(t.pose.has_value());
        EXPECT_EQ(t.cameras_used, (std::vector<std::string>{"left", "middle"}));
    }
    channel->setBlocked("left", true);
    f = sim.frame(3);
    for (const auto& t : f.tools) {
        EXPECT_EQ(t.status, ToolStatus::MISSING);
        EXPECT_FALSE(t.pose.has_value());
    }
    channel->setBlocked("left", false);
    channel->setBlocked("right", false);
    EXPECT_TRUE(channel->blocked().empty());
    EXPECT_EQ(sim.frame(4).tools[0].status, ToolStatus::OK);
}

TEST(RemoteMotion, ARemoteMotionWithoutAChannelIsRefusedNamingTheField) {
    const std::string json = R"({"motions": [
      {"tool": "probe", "type": "remote", "position": [1, 2, 900]},
      {"tool": "reference", "type": "static", "position": [40, 80, 880]}]})";
    try {
        parsePoseSimulatorSettings(remoteParams(json), remoteTools());
        FAIL() << "expected a ConfigError";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("/motions/0/type"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("remote"), std::string::npos) << e.what();
    }
}
