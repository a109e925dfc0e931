#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "trident/simulation/motion.hpp"

using namespace trident::simulation;

TEST(Motion, PivotKeepsTheTipOnThePivotWhileTheToolSweepsTheCone) {
    const Eigen::Vector3d pivot(10, -20, 900), tip(0, -25, -140), up(0, 0, -1);
    const double cone = 30.0;
    auto m = makePivot(pivot, tip, up, cone, 4.0);
    double max_angle = 0.0, min_angle = 180.0;
    for (int i = 0; i < 400; ++i) {
        const Eigen::Isometry3d pose = m->poseAt(i * 0.01);
        EXPECT_LT((pose * tip - pivot).norm(), 1e-9);
        // Angle between the shaft (tip -> tool origin) and `up`.
        const Eigen::Vector3d shaft = (pose.translation() - pivot).normalized();
        const double a = std::acos(std::clamp(shaft.dot(up), -1.0, 1.0)) * 180.0 / std::numbers::pi;
        max_angle = std::max(max_angle, a);
        min_angle = std::min(min_angle, a);
    }
    EXPECT_NEAR(max_angle, cone, 0.5);
    EXPECT_NEAR(min_angle, cone, 0.5);
}

TEST(Motion, DrillMovesTheTipAlongTheAxisToDepthAndBack) {
    const Eigen::Vector3d entry(0, 0, 880), dir(0, 0.6, 0.8), tip(0, 0, -120);
    const Eigen::Matrix3d r = rotationFromEulerDeg({10, 20, 30});
    auto m = makeDrill(entry, dir, tip, r, 10.0, 2.0);
    for (double t : {0.0, 1.0, 2.5, 5.0, 7.5, 10.0}) {
        const Eigen::Vector3d p = m->poseAt(t) * tip;
        const double depth = (p - entry).dot(dir);
        EXPECT_LT(((p - entry) - depth * dir).norm(), 1e-9) << "off axis at t=" << t;
        const double expected = t <= 5.0 ? 2.0 * t : 2.0 * (10.0 - t);
        EXPECT_NEAR(depth, expected, 1e-9) << "t=" << t;
        EXPECT_LT((m->poseAt(t).linear() - r).norm(), 1e-12);
    }
}

TEST(Motion, WaypointsHoldEachPoseInTurnThenTheLast) {
    std::vector<Eigen::Isometry3d> poses;
    for (int k = 0; k < 4; ++k) {
        Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
        m.linear() = rotationFromEulerDeg({10.0 * k, 0, 0});
        m.translation() = Eigen::Vector3d(k, 2.0 * k, 900);
        poses.push_back(m);
    }
    auto m = makeWaypoints(poses, 0.01);
    for (int k = 0; k < 4; ++k) {
        // Early, middle and late in each hold.
        for (double f : {0.01, 0.5, 0.99}) {
            EXPECT_TRUE(m->poseAt((k + f) * 0.01).isApprox(poses[static_cast<std::size_t>(k)])) << k << " " << f;
        }
    }
    EXPECT_TRUE(m->poseAt(1.0).isApprox(poses.back()));
    EXPECT_TRUE(m->poseAt(-1.0).isApprox(poses.front()));
    EXPECT_THROW(makeWaypoints({}, 0.01), std::invalid_argument);
    EXPECT_THROW(makeWaypoints(poses, 0.0), std::invalid_argument);
}

TEST(Motion, RandomSmoothStaysInItsBoxAndIsSmoothAndSeeded) {
    const Eigen::Vector3d c(0, 0, 900), e(100, 50, 80);
    auto a = makeRandomSmooth(c, e, Eigen::Matrix3d::Identity(), 20.0, 0.5, 3);
    auto b = makeRandomSmooth(c, e, Eigen::Matrix3d::Identity(), 20.0, 0.5, 3);
    auto other = makeRandomSmooth(c, e, Eigen::Matrix3d::Identity(), 20.0, 0.5, 4);
    double max_step = 0.0;
    Eigen::Vector3d prev = a->poseAt(0).translation();
    for (int i = 1; i < 2000; ++i) {
        const Eigen::Vector3d p = a->poseAt(i * 0.005).translation();
        EXPECT_TRUE(((p - c).cwiseAbs().array() <= e.array() + 1e-9).all());
        max_step = std::max(max_step, (p - prev).norm());
        prev = p;
    }
    // Top speed is bounded by 2*pi*f*extent: at most ~ 2*pi*0.5*|e| mm/s, i.e. a few mm per 5 ms.
    EXPECT_LT(max_step, 2 * std::numbers::pi * 0.5 * e.norm() * 0.005 + 1e-9);
    EXPECT_LT((a->poseAt(3.7).matrix() - b->poseAt(3.7).matrix()).norm(), 1e-12);
    EXPECT_GT((a->poseAt(3.7).translation() - other->poseAt(3.7).translation()).norm(), 1e-3);
}

TEST(Motion, EulerRotationIsZAfterYAfterX) {
    const Eigen::Matrix3d r = rotationFromEulerDeg({90, 0, 0});
    EXPECT_LT((r * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
    const Eigen::Matrix3d q = rotationFromEulerDeg({90, 0, 90});
    // X first maps y to z; then Z leaves z alone.
    EXPECT_LT((q * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
}
