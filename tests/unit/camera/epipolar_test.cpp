#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "test_points.hpp"
#include "trident/camera/epipolar.hpp"
#include "trident/camera/simulated_rig.hpp"

using namespace trident::camera;
using trident::test::workingVolumePoints;

namespace {

// Ideal pixel as the tracker gets it: detect the distorted pixel, then undistort it.
Eigen::Vector2d ideal(const CameraModel& c, const Eigen::Vector3d& X) { return c.undistortPixel(c.project(X)); }

void expectTrueCorrespondencesOnEpipolarLines(const CameraRig& rig) {
    const std::pair<std::string_view, std::string_view> pairs[] = {{kLeft, kMiddle}, {kMiddle, kRight}, {kLeft, kRight}};
    for (const auto& [a, b] : pairs) {
        const Eigen::Matrix3d F = rig.fundamental(a, b);
        EXPECT_NEAR(F.norm(), 1.0, 1e-12);
        EXPECT_NEAR(F.determinant(), 0.0, 1e-12);  // rank 2
        double worst = 0.0;
        for (const auto& X : workingVolumePoints(500, 21)) {
            const Eigen::Vector2d xa = ideal(rig.at(a), X), xb = ideal(rig.at(b), X);
            worst = std::max(worst, pointLineDistance(epipolarLine(F, xa), xb));
            // And the reverse direction, with F^T.
            worst = std::max(worst, pointLineDistance(epipolarLine(F.transpose(), xb), xa));
        }
        EXPECT_LT(worst, 1e-6) << a << "-" << b;
    }
}

}  // namespace

TEST(Fundamental, TrueCorrespondencesLieOnEpipolarLines) {
    expectTrueCorrespondencesOnEpipolarLines(makeSimulatedRig());
    expectTrueCorrespondencesOnEpipolarLines(makeSimulatedRig({.triangular = true}));
}

TEST(Fundamental, RigAccessorsArePaperMatrices) {
    const CameraRig rig = makeSimulatedRig();
    EXPECT_EQ(rig.Flm(), fundamental(rig.at("left"), rig.at("middle")));
    EXPECT_EQ(rig.Fmr(), fundamental(rig.at("middle"), rig.at("right")));
    EXPECT_EQ(rig.Flr(), fundamental(rig.at("left"), rig.at("right")));
    // F_ba is F_ab^T (up to scale and sign).
    const Eigen::Matrix3d Fml = rig.fundamental("middle", "left");
    EXPECT_LT(std::min((Fml - rig.Flm().transpose()).norm(), (Fml + rig.Flm().transpose()).norm()), 1e-12);
    // Wrong correspondences are far from the line: a point 20 px off in v.
    const Eigen::Vector3d X(30, -40, 800);
    const Eigen::Vector2d xl = ideal(rig.at("left"), X), xm = ideal(rig.at("middle"), X);
    EXPECT_NEAR(pointLineDistance(epipolarLine(rig.Flm(), xl), xm + Eigen::Vector2d(0, 20)), 20.0, 0.5);
    EXPECT_THROW(rig.fundamental("left", "centre"), trident::Error);
    EXPECT_THROW(fundamental(rig.at("left"), rig.at("left")), trident::Error);
}

TEST(Fundamental, CollinearRigGivesCoincidentLinesInTheRightImage) {
    const CameraRig rig = makeSimulatedRig();
    const CameraModel &l = rig.at("left"), &m = rig.at("middle"), &r = rig.at("right");
    for (const auto& X : workingVolumePoints(200, 8)) {
        const Eigen::Vector3d l31 = epipolarLine(rig.Flr(), ideal(l, X));  // eq. 8
        const Eigen::Vector3d l32 = epipolarLine(rig.Fmr(), ideal(m, X));
        const Eigen::Vector2d xr = ideal(r, X);
        EXPECT_LT(pointLineDistance(l31, xr), 1e-6);
        EXPECT_LT(pointLineDistance(l32, xr), 1e-6);
        EXPECT_LT(lineAngle(l31, l32), 1e-9);
        // Points of l31 at the image's left and right borders lie on l32: the same line.
        for (const double u : {-0.5, 2047.5}) {
            const Eigen::Vector2d p(u, -(l31.x() * u + l31.z()) / l31.y());
            EXPECT_LT(pointLineDistance(l32, p), 1e-6);
        }
        EXPECT_FALSE(intersectLines(l31, l32).has_value());
    }
}

TEST(Fundamental, TriangularRigLinesIntersectAtTheTrueRightPoint) {
    const CameraRig rig = makeSimulatedRig({.triangular = true});
    const CameraModel &l = rig.at("left"), &m = rig.at("middle"), &r = rig.at("right");
    double smallest_angle = 10.0;
    for (const auto& X : workingVolumePoints(500, 9)) {
        const Eigen::Vector3d l31 = epipolarLine(rig.Flr(), ideal(l, X));
        const Eigen::Vector3d l32 = epipolarLine(rig.Fmr(), ideal(m, X));
        smallest_angle = std::min(smallest_angle, lineAngle(l31, l32));
        const auto p = intersectLines(l31, l32);
        ASSERT_TRUE(p.has_value());
        EXPECT_LT((*p - ideal(r, X)).norm(), 1e-6) << X.transpose();
    }
    EXPECT_GT(smallest_angle, 0.05);  // well-conditioned intersections in the whole volume
}

TEST(EpipolarHelpers, DistanceAngleIntersection) {
    const Eigen::Vector3d horizontal(0, 2, -20), vertical(3, 0, -30);  // v = 10, u = 10
    EXPECT_DOUBLE_EQ(pointLineDistance(horizontal, {4, 13}), 3.0);
    EXPECT_NEAR(lineAngle(horizontal, vertical), M_PI / 2, 1e-15);
    EXPECT_NEAR(lineAngle(horizontal, -horizontal), 0.0, 1e-15);
    const auto p = intersectLines(horizontal, vertical);
    ASSERT_TRUE(p.has_value());
    EXPECT_LT((*p - Eigen::Vector2d(10, 10)).norm(), 1e-12);
    EXPECT_FALSE(intersectLines(horizontal, Eigen::Vector3d(0, 1, -11)).has_value());
}
