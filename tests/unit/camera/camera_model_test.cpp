#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "test_points.hpp"
#include "trident/camera/camera_model.hpp"
#include "trident/camera/rig.hpp"
#include "trident/camera/simulated_rig.hpp"

using namespace trident::camera;
using trident::test::randomRotation;
using trident::test::workingVolumePoints;

namespace {

// A camera with skew, tangential and k3 terms, to exercise every term of the lens model.
CameraModel fullModelCamera() {
    Intrinsics in;
    in.K << 2900.0, 0.7, 1030.2, 0.0, 2912.5, 540.8, 0.0, 0.0, 1.0;
    in.dist = {-0.21, 0.12, 0.0012, -0.0008, -0.03};
    in.width = 2048;
    in.height = 1088;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.1, 1.0, 0.05).normalized()).toRotationMatrix();
    return {"left", in, R, Eigen::Vector3d(240.0, -10.0, 30.0)};
}

std::vector<CameraModel> testCameras() {
    auto cams = makeSimulatedRig().cameras;
    for (const auto& c : makeSimulatedRig({.triangular = true}).cameras) cams.push_back(c);
    cams.push_back(fullModelCamera());
    return cams;
}

}  // namespace

TEST(SimulatedRig, MatchesTheBriefDefaults) {
    const CameraRig rig = makeSimulatedRig();
    ASSERT_EQ(rig.cameras.size(), 3u);
    EXPECT_EQ(rig.cameras[0].name(), "left");
    EXPECT_EQ(rig.cameras[1].name(), "middle");
    EXPECT_EQ(rig.cameras[2].name(), "right");
    const Intrinsics& in = rig.at("middle").intrinsics();
    EXPECT_NEAR(in.K(0, 0), 16.0 / 0.0055, 1e-9);
    EXPECT_NEAR(in.K(1, 1), 2909.0909, 1e-4);
    EXPECT_DOUBLE_EQ(in.K(0, 2), 1023.5);
    EXPECT_DOUBLE_EQ(in.K(1, 2), 543.5);
    EXPECT_EQ(in.width, 2048);
    EXPECT_EQ(in.height, 1088);
    EXPECT_DOUBLE_EQ(in.dist[0], -0.05);
    EXPECT_TRUE(rig.at("middle").R().isIdentity(0.0));
    EXPECT_TRUE(rig.at("middle").t().isZero(0.0));
    EXPECT_TRUE(rig.at("left").center().isApprox(Eigen::Vector3d(-250, 0, 0), 1e-12));
    EXPECT_TRUE(rig.at("right").center().isApprox(Eigen::Vector3d(250, 0, 0), 1e-12));
    const Eigen::Vector3d verge(0, 0, 900);
    for (const auto& c : rig.cameras) {
        EXPECT_NEAR((c.R().transpose() * c.R() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
        EXPECT_NEAR(c.R().determinant(), 1.0, 1e-12);
        // Verged: the verge point images at the principal point (a fixed point of the lens model).
        EXPECT_LT((c.project(verge) - Eigen::Vector2d(1023.5, 543.5)).norm(), 1e-9) << c.name();
        // Axes: x right, y down; the world y axis stays vertical in every image.
        EXPECT_NEAR(c.R().row(0).dot(Eigen::Vector3d::UnitY()), 0.0, 1e-12);
    }
    // A point to the right of (and below) the verge point is imaged right of (and below) centre.
    const Eigen::Vector2d p = rig.at("middle").project({50, 30, 900});
    EXPECT_GT(p.x(), 1023.5);
    EXPECT_GT(p.y(), 543.5);
}

TEST(SimulatedRig, TriangularRaisesTheMiddleCamera) {
    const CameraRig rig = makeSimulatedRig({.baseline_mm = 200.0, .triangular = true, .middle_rise_mm = 150.0});
    EXPECT_TRUE(rig.at("middle").R().isIdentity(0.0));
    EXPECT_TRUE(rig.at("left").center().isApprox(Eigen::Vector3d(-200, 150, 0), 1e-12));
    EXPECT_TRUE(rig.at("right").center().isApprox(Eigen::Vector3d(200, 150, 0), 1e-12));
    const Eigen::Vector3d a = rig.at("left").center(), b = rig.at("right").center();
    EXPECT_GT((b - a).cross(rig.at("middle").center() - a).norm() / (b - a).norm(), 149.0);  // not collinear
    for (const auto& c : rig.cameras) EXPECT_LT((c.project({0, 0, 900}) - Eigen::Vector2d(1023.5, 543.5)).norm(), 1e-9);
    EXPECT_THROW(makeSimulatedRig({.baseline_mm = 0.0}), std::invalid_argument);
}

TEST(CameraModel, UndistortInvertsDistortionOverTheImage) {
    for (const auto& cam : testCameras()) {
        const auto& in = cam.intrinsics();
        double worst = 0.0;
        for (double v = -0.5; v <= in.height - 0.5; v += in.height / 34.0) {
            for (double u = -0.5; u <= in.width - 0.5; u += in.width / 64.0) {
                const Eigen::Vector2d px(u, v);
                const Eigen::Vector2d ideal = cam.undistortPixel(px);
                worst = std::max(worst, (cam.distortPixel(ideal) - px).norm());
            }
        }
        EXPECT_LT(worst, 1e-6) << cam.name();
        // Corners exactly.
        for (const Eigen::Vector2d& px : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(in.width - 0.5, in.height - 0.5)})
            EXPECT_LT((cam.distortPixel(cam.undistortPixel(px)) - px).norm(), 1e-6);
    }
}

TEST(CameraModel, ProjectUndistortAndIdealProjectionAgree) {
    for (const auto& cam : testCameras()) {
        for (const auto& X : workingVolumePoints(300, 11)) {
            if (!cam.isInFront(X)) continue;
            const Eigen::Vector2d px = cam.project(X);
            EXPECT_LT((cam.undistortPixel(px) - cam.projectIdeal(X)).norm(), 1e-6);
            // Ideal pixel = K [R | t] X.
            const Eigen::Vector3d h = cam.projectionMatrix() * X.homogeneous();
            EXPECT_LT((h.head<2>() / h.z() - cam.projectIdeal(X)).norm(), 1e-9);
            // The viewing ray of the pixel passes through X.
            const Eigen::Vector3d dir = cam.worldRay(px);
            EXPECT_LT(dir.cross(X - cam.center()).norm() / (X - cam.center()).norm(), 1e-9);
            EXPECT_GT(dir.dot(X - cam.center()), 0.0);
            const Eigen::Vector3d ray = cam.normalizedRay(px);
            EXPECT_DOUBLE_EQ(ray.z(), 1.0);
            EXPECT_LT((ray * cam.toCamera(X).z() - cam.toCamera(X)).norm(), 1e-6);
        }
    }
}

TEST(CameraModel, AnalyticJacobianMatchesFiniteDifferences) {
    for (const auto& cam : testCameras()) {
        for (const auto& X : workingVolumePoints(50, 3)) {
            if (!cam.isInFront(X)) continue;
            CameraModel::Jacobian J;
            const Eigen::Vector2d px = cam.project(X, J);
            EXPECT_LT((px - cam.project(X)).norm(), 1e-9);
            CameraModel::Jacobian fd;
            const double h = 1e-3;  // mm
            for (int k = 0; k < 3; ++k) {
                const Eigen::Vector3d d = Eigen::Vector3d::Unit(k) * h;
                fd.col(k) = (cam.project(X + d) - cam.project(X - d)) / (2 * h);
            }
            EXPECT_LT((J - fd).norm(), 1e-6 * J.norm()) << cam.name() << " at " << X.transpose();
        }
    }
}

TEST(CameraModel, InFrontAndInImage) {
    const CameraModel cam = makeSimulatedRig().at("middle");
    EXPECT_TRUE(cam.isInFront({0, 0, 10}));
    EXPECT_FALSE(cam.isInFront({0, 0, -10}));
    EXPECT_FALSE(cam.isInFront({0, 0, 10}, 20.0));
    EXPECT_TRUE(cam.isInImage({-0.5, -0.5}));
    EXPECT_TRUE(cam.isInImage({2047.5, 1087.5}));
    EXPECT_FALSE(cam.isInImage({2047.6, 500}));
    EXPECT_FALSE(cam.isInImage({500, -0.6}));
    EXPECT_FALSE(cam.isInImage({5, 500}, 10.0));
    EXPECT_TRUE(cam.center().isZero(0.0));
}

TEST(RelativeExtrinsics, Eq5MatchesComposedTransforms) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(-500, 500);
    for (int trial = 0; trial < 50; ++trial) {
        // Extrinsics of the left and middle cameras w.r.t. a calibration board (eqs. 1-2).
        const Eigen::Matrix3d R_l = randomRotation(rng), R_m = randomRotation(rng);
        const Eigen::Vector3d T_l(u(rng), u(rng), u(rng)), T_m(u(rng), u(rng), u(rng));
        const RelativePose lm = relativeToMiddle(R_l, T_l, R_m, T_m);
        // Against composition: (board -> left) * (board -> middle)^-1.
        Eigen::Isometry3d board_to_l = Eigen::Isometry3d::Identity(), board_to_m = Eigen::Isometry3d::Identity();
        board_to_l.linear() = R_l;
        board_to_l.translation() = T_l;
        board_to_m.linear() = R_m;
        board_to_m.translation() = T_m;
        const Eigen::Isometry3d m_to_l = board_to_l * board_to_m.inverse();
        EXPECT_LT((lm.R - m_to_l.linear()).norm(), 1e-12);
        EXPECT_LT((lm.t - m_to_l.translation()).norm(), 1e-9);
        // Eq. 4 on a point: x_l = R_lm x_m + T_lm.
        const Eigen::Vector3d X(u(rng), u(rng), u(rng));
        EXPECT_LT(((R_l * X + T_l) - (lm.R * (R_m * X + T_m) + lm.t)).norm(), 1e-9);
    }
}

TEST(RelativeExtrinsics, UnifyToMiddleKeepsEveryImage) {
    // A rig calibrated against a board: the same physical rig seen from a board frame.
    std::mt19937 rng(7);
    const CameraRig truth = makeSimulatedRig({.triangular = true});
    const Eigen::Matrix3d Rb = randomRotation(rng);
    const Eigen::Vector3d tb(100, -50, 700);  // X_mid = Rb X_board + tb
    CameraRig board;
    for (const auto& c : truth.cameras) board.cameras.emplace_back(c.name(), c.intrinsics(), c.R() * Rb, c.R() * tb + c.t());
    const CameraRig unified = unifyToMiddle(board);
    for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_LT((unified.cameras[i].R() - truth.cameras[i].R()).norm(), 1e-12);
        EXPECT_LT((unified.cameras[i].t() - truth.cameras[i].t()).norm(), 1e-9);
    }
    EXPECT_TRUE(unified.at("middle").R().isIdentity(1e-12));
    EXPECT_TRUE(unified.at("middle").t().isZero(1e-9));
    const Eigen::Vector3d Xb(10, 20, 30);
    for (std::size_t i = 0; i < 3; ++i)
        EXPECT_LT((board.cameras[i].project(Xb) - unified.cameras[i].project(Rb * Xb + tb)).norm(), 1e-9);
}

TEST(CameraRig, FindByName) {
    const CameraRig rig = makeSimulatedRig();
    ASSERT_NE(rig.find("right"), nullptr);
    EXPECT_EQ(rig.find("right")->name(), "right");
    EXPECT_EQ(rig.find("centre"), nullptr);
    EXPECT_EQ(rig.indexOf("middle"), 1u);
    EXPECT_FALSE(rig.indexOf("centre").has_value());
    EXPECT_THROW(rig.at("centre"), trident::Error);
    CameraRig two{{rig.cameras[0], rig.cameras[2]}};
    EXPECT_THROW(unifyToMiddle(two), trident::Error);
}
