#include <gtest/gtest.h>

#include "simulation_fixture.hpp"
#include "trident/simulation/pose_simulator.hpp"
#include "trident/simulation/remote.hpp"

using namespace trident;
using namespace trident::simulation;
using namespace trident::simulation::fixture;

namespace {

std::string remoteSite(const std::string& channel) {
    return R"({"rate_hz": 100, "realtime": false, "noise": {"position_mm": 0, "rotation_deg": 0}, "remote": ")" +
           channel + R"(", "motions": [
      {"tool": "probe", "type": "remote", "position": [1, 2, 900], "rotation_deg": [180, 0, 0]},
      {"tool": "reference", "type": "static", "position": [40, 80, 880]}]})";
}

}  // namespace

TEST(RemoteMotion, HoldsItsInitialPoseUntilSomethingIsPlayed) {
    PoseSimulator sim(parsePoseSimulatorSettings(trackerParams(remoteSite("t-initial")), probeAndReference()));
    for (std::uint64_t i : {0u, 10u, 500u}) {
        EXPECT_LT((sim.truth("probe", i).translation() - Eigen::Vector3d(1, 2, 900)).norm(), 1e-12);
    }
}

TEST(RemoteMotion, APlayedMotionStartsAtTheNextPoseAndCanBeCleared) {
    PoseSimulator sim(parsePoseSimulatorSettings(trackerParams(remoteSite("t-play")), probeAndReference()));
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
    EXPECT_NEAR(channel->playedSeconds("probe").value(), 0.5, 1e-9) << "frames 300 .. 350 at 100 Hz";
    EXPECT_FALSE(channel->playedSeconds("reference").has_value()) << "nothing played for it";
    channel->clear("probe");
    EXPECT_LT((sim.truth("probe", 400).translation() - Eigen::Vector3d(1, 2, 900)).norm(), 1e-12);
}

TEST(RemoteMotion, BlockedCamerasAreReportedAndLeftOutOfThePoses) {
    PoseSimulator sim(parsePoseSimulatorSettings(trackerParams(remoteSite("t-block")), probeAndReference()));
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
        parsePoseSimulatorSettings(trackerParams(json), probeAndReference());
        FAIL() << "expected a ConfigError";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("/motions/0/type"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("remote"), std::string::npos) << e.what();
    }
}

TEST(RemoteMotion, AFaultMakesTheSimulatorFailUntilItIsCleared) {
    PoseSimulator sim(parsePoseSimulatorSettings(trackerParams(remoteSite("t-fault")), probeAndReference()));
    auto channel = remoteChannel("t-fault");
    EXPECT_EQ(sim.frame(1).tools.size(), 2u);
    channel->setFault("cable pulled");
    try {
        sim.frame(2);
        ADD_FAILURE() << "a frame while the fault is set";
    } catch (const DeviceError& e) {
        EXPECT_NE(std::string(e.what()).find("cable pulled"), std::string::npos) << e.what();
    }
    channel->setFault("");
    EXPECT_FALSE(channel->fault());
    EXPECT_EQ(sim.frame(3).tools.size(), 2u);
}
