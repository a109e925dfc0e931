// Entry / exit / angle deviation (paper Fig. 9c) and the depth and lateral components, on analytic cases.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "trident/deviation/deviation.hpp"
#include "trident/sdk/errors.hpp"

namespace dv = trident::deviation;
using Eigen::Vector3d;

namespace {

constexpr double kPi = 3.14159265358979323846;
const Vector3d kEntry(12.0, -30.5, 41.0);
const Vector3d kAxis = Vector3d(0.2, -0.3, -1.0).normalized();
constexpr double kLength = 10.0;
const Vector3d kApex = kEntry + kLength * kAxis;

}  // namespace

TEST(Deviation, IdenticalAxesHaveNoDeviation) {
    const auto d = dv::computeDeviation(kEntry, kApex, kEntry, kApex);
    EXPECT_NEAR(d.entry_mm, 0.0, 1e-12);
    EXPECT_NEAR(d.exit_mm, 0.0, 1e-12);
    EXPECT_NEAR(d.angle_deg, 0.0, 1e-9);
    EXPECT_NEAR(d.depth_mm, 0.0, 1e-12);
}

TEST(Deviation, PureOffsetMovesEntryAndExitEquallyWithNoAngle) {
    const Vector3d offset(0.3, 0.4, -0.25);
    const auto d = dv::computeDeviation(kEntry, kApex, kEntry + offset, kApex + offset);
    EXPECT_NEAR(d.entry_mm, offset.norm(), 1e-12);
    EXPECT_NEAR(d.exit_mm, offset.norm(), 1e-12);
    EXPECT_NEAR(d.angle_deg, 0.0, 1e-7);
    const double along = offset.dot(kAxis);
    EXPECT_NEAR(d.depth_mm, along, 1e-12);
    const double across = std::sqrt(offset.squaredNorm() - along * along);
    EXPECT_NEAR(d.lateral_entry_mm, across, 1e-12);
    EXPECT_NEAR(d.lateral_exit_mm, across, 1e-12);
}

TEST(Deviation, PureTiltAboutTheEntry) {
    const Vector3d perp = kAxis.unitOrthogonal();
    for (double theta_deg : {0.5, 2.23, 10.0, 45.0, 120.0}) {
        const double th = theta_deg * kPi / 180.0;
        const Eigen::AngleAxisd tilt(th, perp);
        const Vector3d apex = kEntry + kLength * (tilt * kAxis);
        const auto d = dv::computeDeviation(kEntry, kApex, kEntry, apex);
        EXPECT_NEAR(d.entry_mm, 0.0, 1e-12);
        EXPECT_NEAR(d.angle_deg, theta_deg, 1e-9);
        EXPECT_NEAR(d.exit_mm, 2.0 * kLength * std::sin(th / 2.0), 1e-9);  // chord
        EXPECT_NEAR(d.lateral_exit_mm, kLength * std::sin(th), 1e-9);
        EXPECT_NEAR(d.depth_mm, kLength * (std::cos(th) - 1.0), 1e-9);  // a tilted hole of equal length ends shallower
        EXPECT_LT(d.depth_mm, 0.0);
    }
}

TEST(Deviation, DepthSignIsPositiveWhenDeeperThanPlanned) {
    const auto deeper = dv::computeDeviation(kEntry, kApex, kEntry, kApex + 1.5 * kAxis);
    EXPECT_NEAR(deeper.depth_mm, 1.5, 1e-12);
    EXPECT_NEAR(deeper.exit_mm, 1.5, 1e-12);
    EXPECT_NEAR(deeper.lateral_exit_mm, 0.0, 1e-12);
    EXPECT_NEAR(deeper.angle_deg, 0.0, 1e-7);
    const auto shallower = dv::computeDeviation(kEntry, kApex, kEntry, kApex - 0.7 * kAxis);
    EXPECT_NEAR(shallower.depth_mm, -0.7, 1e-12);
    EXPECT_NEAR(shallower.exit_mm, 0.7, 1e-12);
}

TEST(Deviation, AngleIsBetweenDirectedAxes) {
    const auto reversed = dv::computeDeviation(kEntry, kApex, kApex, kEntry);
    EXPECT_NEAR(reversed.angle_deg, 180.0, 1e-9);
    EXPECT_NEAR(reversed.entry_mm, kLength, 1e-12);
    // The angle does not depend on the actual axis' length.
    const Vector3d dir = Eigen::AngleAxisd(0.1, kAxis.unitOrthogonal()) * kAxis;
    const auto a = dv::computeDeviation(kEntry, kApex, kEntry, kEntry + 3.0 * dir);
    const auto b = dv::computeDeviation(kEntry, kApex, kEntry, kEntry + 30.0 * dir);
    EXPECT_NEAR(a.angle_deg, b.angle_deg, 1e-9);
    EXPECT_NEAR(a.angle_deg, 0.1 * 180.0 / kPi, 1e-9);
}

TEST(Deviation, RefusesUndefinedAxesAndNonFinitePoints) {
    EXPECT_THROW(dv::computeDeviation(kEntry, kEntry, kEntry, kApex), trident::ConfigError);
    EXPECT_THROW(dv::computeDeviation(kEntry, kApex, kApex, kApex), trident::ConfigError);
    const Vector3d nan = Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    EXPECT_THROW(dv::computeDeviation(kEntry, kApex, nan, kApex), trident::ConfigError);
    try {
        dv::computeDeviation(kEntry, kEntry, kEntry, kApex);
    } catch (const trident::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("planned"), std::string::npos) << e.what();
    }
}
