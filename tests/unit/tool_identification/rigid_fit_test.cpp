#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <random>

#include "scene.hpp"
#include "trident/tool_identification/rigid_fit.hpp"

using namespace trident::tool_identification;
using namespace trident::tool_identification::test;

namespace {

std::vector<Eigen::Vector3d> transformed(const Eigen::Isometry3d& t, const std::vector<Eigen::Vector3d>& pts) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& p : pts) out.push_back(t * p);
    return out;
}

std::vector<Eigen::Vector3d> randomModel(std::mt19937& rng, int n) {
    std::uniform_real_distribution<double> u(-60.0, 60.0);
    std::vector<Eigen::Vector3d> m;
    for (int i = 0; i < n; ++i) m.emplace_back(u(rng), u(rng), u(rng));
    return m;
}

}  // namespace

TEST(RigidFit, ExactRecoveryWithoutNoise) {
    std::mt19937 rng(11);
    for (int trial = 0; trial < 200; ++trial) {
        const int n = 3 + trial % 6;
        const auto model = randomModel(rng, n);
        const Eigen::Isometry3d truth = randomPose(rng);
        const RigidFit fit = fitRigid(model, transformed(truth, model));
        ASSERT_TRUE(fit.valid) << fit.message;
        EXPECT_NEAR(fit.transform.linear().determinant(), 1.0, 1e-12);
        EXPECT_LT((fit.transform.linear() - truth.linear()).norm(), 1e-10);
        EXPECT_LT((fit.transform.translation() - truth.translation()).norm(), 1e-8);
        EXPECT_LT(fit.fre_mm, 1e-9);
        ASSERT_EQ(fit.residuals_mm.size(), static_cast<std::size_t>(n));
    }
}

TEST(RigidFit, HandpieceAnalytic) {
    // A 90 deg rotation about z and a translation: R (x, y, z) = (-y, x, z).
    const auto tool = handpiece();
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
    truth.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    truth.translation() = Eigen::Vector3d(10.0, -20.0, 900.0);
    const std::vector<Eigen::Vector3d> measured = {{10.0, -60.0, 900.0}, {10.0, 15.0, 900.0}, {-45.0, -20.0, 900.0}};
    const RigidFit fit = fitRigid(tool.markers, measured);
    ASSERT_TRUE(fit.valid);
    EXPECT_LT((fit.transform.matrix() - truth.matrix()).norm(), 1e-10);
    EXPECT_LT(fit.fre_mm, 1e-10);
}

TEST(RigidFit, ProperRotationForReflectedInput) {
    std::mt19937 rng(12);
    Eigen::Matrix3d mirror = Eigen::Matrix3d::Identity();
    mirror(0, 0) = -1.0;
    for (int trial = 0; trial < 100; ++trial) {
        // Non-planar: the mirror image cannot be reached by a rotation; the fit stays proper.
        const auto model = randomModel(rng, 4 + trial % 3);
        const Eigen::Isometry3d pose = randomPose(rng);
        std::vector<Eigen::Vector3d> measured;
        for (const auto& m : model) measured.push_back(pose * (mirror * m));
        const RigidFit fit = fitRigid(model, measured);
        ASSERT_TRUE(fit.valid);
        EXPECT_NEAR(fit.transform.linear().determinant(), 1.0, 1e-12);
        EXPECT_LT((fit.transform.linear().transpose() * fit.transform.linear() - Eigen::Matrix3d::Identity()).norm(),
                  1e-12);
        // The best proper fit to a mirror image leaves 4 lambda_min of squared error (lambda_min the
        // smallest eigenvalue of the centred scatter): FRE = 2 sqrt(lambda_min / n).
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (const auto& m : model) c += m;
        c /= static_cast<double>(model.size());
        Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
        for (const auto& m : model) scatter += (m - c) * (m - c).transpose();
        const double lambda_min = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues()(0);
        EXPECT_NEAR(fit.fre_mm, 2.0 * std::sqrt(lambda_min / static_cast<double>(model.size())), 1e-9);
        EXPECT_GT(fit.fre_mm, 0.0);
    }
    // Planar (3 markers): the mirror image of a planar set IS a rotation of it; exact, det +1.
    const auto tool = handpiece();
    const Eigen::Isometry3d pose = randomPose(rng);
    std::vector<Eigen::Vector3d> measured;
    for (const auto& m : tool.markers) measured.push_back(pose * (mirror * m));
    const RigidFit fit = fitRigid(tool.markers, measured);
    ASSERT_TRUE(fit.valid);
    EXPECT_NEAR(fit.transform.linear().determinant(), 1.0, 1e-12);
    EXPECT_LT(fit.fre_mm, 1e-9);
}

TEST(RigidFit, RejectsDegenerateInput) {
    const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {10, 0, 0}, {25, 0, 0}};
    EXPECT_FALSE(fitRigid(line, line).valid);
    const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {10, 0, 0}};
    EXPECT_FALSE(fitRigid(two, two).valid);
    const auto tool = handpiece();
    EXPECT_FALSE(fitRigid(tool.markers, line).valid);  // measured collinear
    EXPECT_FALSE(fitRigid(tool.markers, two).valid);   // counts differ
    auto bad = tool.markers;
    bad[1].x() = std::nan("");
    EXPECT_FALSE(fitRigid(tool.markers, bad).valid);
    EXPECT_FALSE(fitRigid(tool.markers, tool.markers, {Eigen::Matrix3d::Identity()}).valid);
}

TEST(RigidFit, InverseTraceWeightsDiscountANoisyPoint) {
    std::mt19937 rng(13);
    const auto tool = reference();
    double err_weighted = 0.0, err_unit = 0.0;
    for (int trial = 0; trial < 200; ++trial) {
        const Eigen::Isometry3d truth = randomPose(rng);
        std::vector<Eigen::Vector3d> measured;
        std::vector<Eigen::Matrix3d> covs;
        for (std::size_t i = 0; i < tool.markers.size(); ++i) {
            const double s = i == 2 ? 0.5 : 0.02;
            measured.push_back(truth * tool.markers[i] + gaussian(rng, s));
            covs.push_back(Eigen::Matrix3d::Identity() * s * s);
        }
        const RigidFit w = fitRigid(tool.markers, measured, covs, Weighting::INVERSE_TRACE);
        const RigidFit u = fitRigid(tool.markers, measured, covs, Weighting::UNIT);
        ASSERT_TRUE(w.valid && u.valid);
        err_weighted += (w.transform.translation() - truth.translation()).squaredNorm();
        err_unit += (u.transform.translation() - truth.translation()).squaredNorm();
    }
    EXPECT_LT(err_weighted, 0.5 * err_unit);
}

// Monte Carlo: the first-order tip covariance and pose covariance match the scatter of the fit.
TEST(RigidFit, PredictedCovarianceMatchesMonteCarlo) {
    std::mt19937 rng(14);
    const auto tool = handpiece();
    const Eigen::Isometry3d truth = randomPose(rng);
    // Anisotropic, different per point: depth (z) worse than x, y as in triangulation.
    std::vector<Eigen::Matrix3d> covs;
    std::vector<Eigen::Matrix3d> roots;
    for (int i = 0; i < 3; ++i) {
        Eigen::Matrix3d l = Eigen::Vector3d(0.02, 0.025, 0.06 + 0.02 * i).asDiagonal();
        roots.push_back(l);
        covs.push_back(l * l.transpose());
    }
    const int trials = 4000;
    std::vector<Eigen::Vector3d> tips;
    Eigen::Matrix3d predicted = Eigen::Matrix3d::Zero();
    double mahal = 0.0;
    std::normal_distribution<double> n(0.0, 1.0);
    for (int t = 0; t < trials; ++t) {
        std::vector<Eigen::Vector3d> measured;
        for (int i = 0; i < 3; ++i)
            measured.push_back(truth * tool.markers[static_cast<std::size_t>(i)] +
                               roots[static_cast<std::size_t>(i)] * Eigen::Vector3d(n(rng), n(rng), n(rng)));
        const RigidFit fit = fitRigid(tool.markers, measured, covs);
        ASSERT_TRUE(fit.valid && fit.has_covariance);
        tips.push_back(fit.transform * *tool.tip);
        predicted += predictedPointCovariance(fit, *tool.tip);
        const auto e = poseError(fit, truth);
        mahal += e.dot(fit.pose_covariance.inverse() * e);
    }
    predicted /= trials;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : tips) mean += p;
    mean /= trials;
    Eigen::Matrix3d empirical = Eigen::Matrix3d::Zero();
    for (const auto& p : tips) empirical += (p - mean) * (p - mean).transpose();
    empirical /= (trials - 1);
    EXPECT_LT((mean - truth * *tool.tip).norm(), 0.05);  // unbiased to first order
    EXPECT_NEAR(empirical.trace() / predicted.trace(), 1.0, 0.1);
    EXPECT_LT((empirical - predicted).norm() / predicted.norm(), 0.15);
    EXPECT_NEAR(mahal / trials, 6.0, 0.6);  // chi^2 with 6 degrees of freedom
    // The tip, 140 mm from the markers, is less precise than the markers themselves.
    EXPECT_GT(predicted.trace(), (covs[0].trace() + covs[1].trace() + covs[2].trace()) / 3.0);
}

TEST(RigidFit, ExpectedFreMatchesNoise) {
    std::mt19937 rng(15);
    for (const auto& tool : {handpiece(), reference()}) {
        const double sigma = 0.04;
        const std::vector<Eigen::Matrix3d> covs(tool.markers.size(), Eigen::Matrix3d::Identity() * sigma * sigma);
        double fre2 = 0.0;
        const int trials = 3000;
        for (int t = 0; t < trials; ++t) {
            const Eigen::Isometry3d truth = randomPose(rng);
            std::vector<Eigen::Vector3d> measured;
            for (const auto& m : tool.markers) measured.push_back(truth * m + gaussian(rng, sigma));
            const RigidFit fit = fitRigid(tool.markers, measured, covs);
            fre2 += fit.fre_mm * fit.fre_mm;
        }
        const double e = expectedFre(covs);
        EXPECT_NEAR(std::sqrt(fre2 / trials) / e, 1.0, 0.05) << tool.name;
        const double n = static_cast<double>(tool.markers.size());
        EXPECT_NEAR(e, sigma * std::sqrt((3 * n - 6) / n), 1e-12);
    }
}
