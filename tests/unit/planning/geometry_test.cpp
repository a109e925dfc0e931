// Distances between the implant cylinder and tubes, against closed-form values.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "trident/planning/geometry.hpp"

namespace pl = trident::planning;

namespace {

// Vertical cylinder: platform at the origin, apex 10 mm below (-z), radius 2.
const pl::Cylinder kCyl{{0, 0, 0}, {0, 0, -10}, 2.0};

}  // namespace

TEST(Geometry, SignedDistanceToAFlatEndedCylinder) {
    EXPECT_NEAR(pl::signedDistance(kCyl, {5, 0, -4}), 3.0, 1e-12);                  // beside the wall
    EXPECT_NEAR(pl::signedDistance(kCyl, {1, 0, -13}), 3.0, 1e-12);                 // below the flat apex
    EXPECT_NEAR(pl::signedDistance(kCyl, {5, 0, -14}), 5.0, 1e-12);                 // beyond the rim: 3-4-5
    EXPECT_NEAR(pl::signedDistance(kCyl, {0, 0, -9}), -1.0, 1e-12);                 // inside, 1 mm from the apex
    EXPECT_NEAR(pl::signedDistance(kCyl, {1.5, 0, -5}), -0.5, 1e-12);               // inside, 0.5 mm from the wall
    EXPECT_NEAR(pl::signedDistance(kCyl, {0, 0, 2}), 2.0, 1e-12);                   // above the platform
}

TEST(Geometry, SegmentMinimumIsFoundInsideTheSegment) {
    // A segment passing under the apex, off-centre: the closest points are under the rim.
    Eigen::Vector3d closest;
    const double d = pl::segmentDistance(kCyl, {5, -7, -12}, {5, 9, -12}, &closest);
    EXPECT_NEAR(d, std::sqrt(3.0 * 3.0 + 2.0 * 2.0), 1e-7);
    EXPECT_NEAR(closest.y(), 0.0, 1e-4);
    // Parallel to the wall: constant distance along its overlap.
    EXPECT_NEAR(pl::segmentDistance(kCyl, {0, 6, 3}, {0, 6, -30}), 4.0, 1e-9);
    // A segment through the cylinder: the deepest point is on the axis, 2 mm inside.
    EXPECT_NEAR(pl::segmentDistance(kCyl, {-8, 0, -5}, {8, 0, -5}), -2.0, 1e-7);
}

TEST(Geometry, TubeDistanceSubtractsTheTubeRadiusAndTakesTheNearestSegment) {
    const std::vector<Eigen::Vector3d> canal{{-20, 10, -14}, {0, 0, -14}, {20, 10, -14}};
    // Nearest point (0, 0, -14): 4 mm below the apex face, minus the 1.2 mm tube.
    EXPECT_NEAR(pl::tubeDistance(kCyl, canal, 1.2), 2.8, 1e-7);
    EXPECT_NEAR(pl::tubeDistance(kCyl, {{0, 0, -14}}, 1.0), 3.0, 1e-12);  // a single point is a sphere
    EXPECT_TRUE(std::isinf(pl::tubeDistance(kCyl, {}, 1.0)));
    // An inclined cylinder: the distance does not depend on the frame.
    const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -3).normalized();
    Eigen::Vector3d e1, e2;
    pl::perpendicularBasis(axis, e1, e2);
    EXPECT_NEAR(e1.dot(axis), 0.0, 1e-12);
    EXPECT_NEAR(e2.dot(e1), 0.0, 1e-12);
    EXPECT_NEAR(e1.cross(e2).dot(axis), 1.0, 1e-12);
    const pl::Cylinder tilted{{1, 1, 1}, Eigen::Vector3d(1, 1, 1) + 10 * axis, 2.0};
    const Eigen::Vector3d a = Eigen::Vector3d(1, 1, 1) + 5 * axis + 6 * e1 - 20 * e2;
    const Eigen::Vector3d b = a + 40 * e2;
    EXPECT_NEAR(pl::tubeDistance(tilted, {a, b}, 1.5), 6 - 2 - 1.5, 1e-7);
}
