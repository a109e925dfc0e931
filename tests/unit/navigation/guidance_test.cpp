#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "trident/navigation/guidance.hpp"

using namespace trident::navigation;

TEST(Guidance, AnalyticOffsetsOnAVerticalAxis) {
    const PlannedAxis plan{{0, 0, 0}, {0, 0, 10}};
    const auto g = computeGuidance({1, 0, 3}, {0, 0, 2}, plan);
    EXPECT_NEAR(g.lateral_mm, 1.0, 1e-12);
    EXPECT_NEAR(g.depth_mm, 3.0, 1e-12);
    EXPECT_NEAR(g.depth_to_apex_mm, 7.0, 1e-12);
    EXPECT_NEAR(g.entry_distance_mm, std::sqrt(10.0), 1e-12);
    EXPECT_NEAR(g.angle_deg, 0.0, 1e-9);
    EXPECT_NEAR(g.axis.norm(), 1.0, 1e-12);
}

TEST(Guidance, AngleAndDepthPastTheApex) {
    const PlannedAxis plan{{0, 0, 0}, {0, 0, 10}};
    const double t = 12.0 * std::numbers::pi / 180.0;
    const auto g = computeGuidance({0, 0, 11}, {std::sin(t), 0, std::cos(t)}, plan);
    EXPECT_NEAR(g.angle_deg, 12.0, 1e-9);
    EXPECT_NEAR(g.depth_to_apex_mm, -1.0, 1e-12);
    EXPECT_NEAR(computeGuidance({0, 0, 5}, {0, 0, -1}, plan).angle_deg, 180.0, 1e-9);
}

TEST(Guidance, PolylineDistances) {
    const std::vector<Eigen::Vector3d> canal{{0, 0, 0}, {10, 0, 0}, {10, 10, 0}};
    EXPECT_NEAR(distanceToPolyline({5, 3, 0}, canal), 3.0, 1e-12);
    EXPECT_NEAR(distanceToPolyline({12, 5, 4}, canal), std::sqrt(4.0 + 16.0), 1e-12);
    EXPECT_NEAR(distanceToPolyline({-3, 4, 0}, canal), 5.0, 1e-12);  // beyond the first vertex
    // A segment crossing above the canal at height 2.
    EXPECT_NEAR(segmentToPolylineDistance({5, -5, 2}, {5, 5, 2}, canal), 2.0, 1e-12);
    EXPECT_TRUE(std::isinf(distanceToPolyline({0, 0, 0}, {})));
}
