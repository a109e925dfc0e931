#include <gtest/gtest.h>

#include <cmath>

#include "simulation_fixture.hpp"
#include "trident/simulation/pose_simulator.hpp"

using namespace trident;
using namespace trident::simulation;
using namespace trident::simulation::fixture;

namespace {

const char* kParams = R"({
  "rate_hz": 100, "realtime": false, "seed": 11,
  "noise": {"position_mm": 0.05, "rotation_deg": 0.02},
  "dropout_probability": 0.1,
  "motions": [
    {"tool": "probe", "type": "pivot", "pivot": [0, 0, 900], "cone_deg": 25},
    {"tool": "reference", "type": "static", "position": [40, 80, 880], "rotation_deg": [180, 0, 0]}
  ]})";

std::string errorOf(const std::string& json) {
    try {
        parsePoseSimulatorSettings(trackerParams(json), probeAndReference());
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "<no error>";
}

}  // namespace

TEST(PoseSimulator, SameSeedSameFrames) {
    const PoseSimulator a(parsePoseSimulatorSettings(trackerParams(kParams), probeAndReference()));
    const PoseSimulator b(parsePoseSimulatorSettings(trackerParams(kParams), probeAndReference()));
    for (std::uint64_t i : {0u, 1u, 57u, 999u}) {
        const auto fa = a.frame(i), fb = b.frame(i);
        ASSERT_EQ(fa.tools.size(), 2u);
        for (std::size_t k = 0; k < 2; ++k) {
            EXPECT_EQ(fa.tools[k].status, fb.tools[k].status);
            if (fa.tools[k].pose) {
                EXPECT_EQ(fa.tools[k].pose->matrix().matrix(), fb.tools[k].pose->matrix().matrix());
            }
        }
    }
}

TEST(PoseSimulator, NoiseAndDropoutsMatchTheirSettings) {
    const PoseSimulator sim(parsePoseSimulatorSettings(trackerParams(kParams), probeAndReference()));
    const int n = 4000;
    int missing = 0, seen = 0;
    double sum_sq = 0.0;
    for (int i = 0; i < n; ++i) {
        const auto f = sim.frame(static_cast<std::uint64_t>(i));
        const auto& ref = f.tools[1];
        if (ref.status == ToolStatus::MISSING) {
            EXPECT_FALSE(ref.pose.has_value());
            ++missing;
            continue;
        }
        ASSERT_EQ(ref.status, ToolStatus::OK);
        EXPECT_EQ(ref.pose->from(), "reference");
        EXPECT_EQ(ref.pose->to(), "tracker");
        const Eigen::Vector3d err = ref.pose->translation() - sim.truth("reference", static_cast<std::uint64_t>(i)).translation();
        sum_sq += err.squaredNorm();
        ++seen;
    }
    const double per_axis_sigma = std::sqrt(sum_sq / (3.0 * seen));
    EXPECT_NEAR(per_axis_sigma, 0.05, 0.003);
    EXPECT_NEAR(static_cast<double>(missing) / n, 0.1, 0.02);
}

TEST(PoseSimulator, NoiselessPivotHasItsTipOnThePivot) {
    std::string p = kParams;
    p.replace(p.find("\"position_mm\": 0.05"), 19, "\"position_mm\": 0.0");
    p.replace(p.find("\"rotation_deg\": 0.02"), 20, "\"rotation_deg\": 0.0");
    const PoseSimulator sim(parsePoseSimulatorSettings(trackerParams(p), probeAndReference()));
    for (std::uint64_t i = 0; i < 300; ++i) {
        const auto f = sim.frame(i);
        if (!f.tools[0].pose) continue;
        EXPECT_LT((f.tools[0].pose->applyToPoint({0, 0, -120}) - Eigen::Vector3d(0, 0, 900)).norm(), 1e-9);
    }
}

TEST(PoseSimulator, ConfigErrorsNameTheirPath) {
    EXPECT_NE(errorOf(R"({"rate": 5, "motions": []})").find("site.json: /tracker/params/rate: unknown key"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"rate_hz": -5, "motions": []})").find("/rate_hz: expected a number in"), std::string::npos);
    const auto unknown_tool = errorOf(R"({"motions": [{"tool": "drill", "type": "static", "position": [0,0,900]}]})");
    EXPECT_NE(unknown_tool.find("/motions/0/tool: no tool named 'drill'"), std::string::npos) << unknown_tool;
    const auto bad_type = errorOf(R"({"motions": [{"tool": "probe", "type": "spin"}]})");
    EXPECT_NE(bad_type.find("/motions/0/type: expected one of static, pivot, drill, random"), std::string::npos)
        << bad_type;
    const auto unscripted = errorOf(R"({"motions": [{"tool": "probe", "type": "static", "position": [0,0,900]}]})");
    EXPECT_NE(unscripted.find("/motions: no motion for tool 'reference'"), std::string::npos) << unscripted;
    const auto pivot_without_tip =
        errorOf(R"({"motions": [{"tool": "reference", "type": "pivot", "pivot": [0,0,900]},
                                {"tool": "probe", "type": "static", "position": [0,0,900]}]})");
    EXPECT_NE(pivot_without_tip.find("needs a tool with a tip"), std::string::npos) << pivot_without_tip;
}
