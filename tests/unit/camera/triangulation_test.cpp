#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <sstream>

#include "test_points.hpp"
#include "trident/camera/simulated_rig.hpp"
#include "trident/triangulation/crlb.hpp"
#include "trident/triangulation/transfer.hpp"
#include "trident/triangulation/triangulate.hpp"

using namespace trident::camera;
using namespace trident::triangulation;
using trident::test::workingVolumePoints;

namespace {

std::vector<Observation> observe(const std::vector<CameraModel>& cams, const std::vector<std::size_t>& views,
                                 const Eigen::Vector3d& X) {
    std::vector<Observation> obs;
    for (auto v : views) obs.push_back({v, cams[v].project(X)});
    return obs;
}

std::vector<CameraModel> subset(const std::vector<CameraModel>& cams, const std::vector<std::size_t>& views) {
    std::vector<CameraModel> out;
    for (auto v : views) out.push_back(cams[v]);
    return out;
}

const std::vector<std::vector<std::size_t>> kViewSets = {{0, 1}, {1, 2}, {0, 2}, {0, 1, 2}};

struct MonteCarlo {
    double rms_mm = 0.0;                   // empirical sqrt(mean |X^ - X|^2)
    Eigen::Matrix3d covariance;            // empirical covariance of X^
    double mean_reported_trace = 0.0;      // mean trace of the reported covariance
    int failures = 0;
};

// Common random numbers: every trial draws noise for every camera of the rig, whichever views are
// used, so that view sets compared with the same seed see the same noise on their shared cameras.
MonteCarlo monteCarlo(const std::vector<CameraModel>& cams, const std::vector<std::size_t>& views,
                      const Eigen::Vector3d& X, double sigma, int trials, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, sigma);
    TriangulationOptions opt;
    opt.sigma_px = sigma;
    std::vector<Eigen::Vector3d> errors;
    MonteCarlo mc;
    for (int t = 0; t < trials; ++t) {
        std::vector<Eigen::Vector2d> n(cams.size());
        for (auto& v : n) v = {noise(rng), noise(rng)};
        auto obs = observe(cams, views, X);
        for (auto& o : obs) o.pixel += n[o.camera];
        const TriangulatedPoint p = triangulate(cams, obs, opt);
        if (!p.ok()) {
            ++mc.failures;
            continue;
        }
        errors.push_back(p.point - X);
        mc.mean_reported_trace += p.covariance.trace();
    }
    const double n = static_cast<double>(errors.size());
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& e : errors) {
        mean += e / n;
        mc.rms_mm += e.squaredNorm() / n;
    }
    mc.rms_mm = std::sqrt(mc.rms_mm);
    mc.covariance.setZero();
    for (const auto& e : errors) mc.covariance += (e - mean) * (e - mean).transpose() / (n - 1.0);
    mc.mean_reported_trace /= n;
    return mc;
}

}  // namespace

TEST(Triangulation, NoiselessIsExactWithTwoAndThreeViews) {
    for (const bool triangular : {false, true}) {
        const auto cams = makeSimulatedRig({.triangular = triangular}).cameras;
        for (const auto& X : workingVolumePoints(200, 17)) {
            for (const auto& views : kViewSets) {
                const auto obs = observe(cams, views, X);
                const TriangulatedPoint p = triangulate(cams, obs);
                ASSERT_TRUE(p.ok()) << p.message;
                EXPECT_TRUE(p.converged);
                EXPECT_LT((p.point - X).norm(), 1e-6) << X.transpose();
                EXPECT_LT(p.rms_px, 1e-6);
                ASSERT_EQ(p.residuals.size(), views.size());
                for (std::size_t i = 0; i < views.size(); ++i) {
                    EXPECT_EQ(p.residuals[i].camera, views[i]);
                    EXPECT_LT(p.residuals[i].residual_px.norm(), 1e-6);
                }
                // The linear estimate alone is exact on noiseless data too.
                const auto lin = triangulateLinear(cams, obs);
                ASSERT_TRUE(lin.has_value());
                EXPECT_LT((*lin - X).norm(), 1e-6);
            }
        }
    }
}

TEST(Triangulation, ResidualsAndCovarianceAreReported) {
    const auto cams = makeSimulatedRig().cameras;
    const Eigen::Vector3d X(40, -25, 850);
    auto obs = observe(cams, {0, 1, 2}, X);
    obs[1].pixel += Eigen::Vector2d(0.3, -0.2);
    TriangulationOptions opt;
    opt.sigma_px = 0.05;
    const TriangulatedPoint p = triangulate(cams, obs, opt);
    ASSERT_TRUE(p.ok()) << p.message;
    double sum = 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
        const Eigen::Vector2d r = obs[i].pixel - cams[i].project(p.point);
        EXPECT_LT((p.residuals[i].residual_px - r).norm(), 1e-12);
        sum += r.squaredNorm();
    }
    EXPECT_NEAR(p.rms_px, std::sqrt(sum / 3.0), 1e-12);
    EXPECT_GT(p.rms_px, 0.05);
    // At the optimum the gradient J^T r vanishes.
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < 3; ++i) {
        CameraModel::Jacobian J;
        cams[i].project(p.point, J);
        g += J.transpose() * p.residuals[i].residual_px;
    }
    EXPECT_LT(g.norm(), 1e-8);
    EXPECT_LT((p.covariance - p.covariance.transpose()).norm(), 1e-15);
    EXPECT_GT(p.covariance.eigenvalues().real().minCoeff(), 0.0);
    // Reported covariance = sigma^2 (J^T J)^-1, the bound evaluated at the estimate.
    const PrecisionBound b = cramerRaoBound(cams, p.point, 0.05);
    ASSERT_TRUE(b.valid);
    EXPECT_LT((p.covariance - b.covariance).norm(), 1e-9 * b.covariance.norm());
}

TEST(Triangulation, MonteCarloErrorMatchesTheCramerRaoBound) {
    const double sigma = 0.05;
    for (const bool triangular : {false, true}) {
        const auto cams = makeSimulatedRig({.triangular = triangular}).cameras;
        unsigned seed = 1234;
        for (const Eigen::Vector3d& X : {Eigen::Vector3d(20, -10, 560), Eigen::Vector3d(-150, 80, 900),
                                        Eigen::Vector3d(300, -150, 1350)}) {
            const PrecisionBound bound = cramerRaoBound(cams, X, sigma);
            ASSERT_TRUE(bound.valid);
            const MonteCarlo mc = monteCarlo(cams, {0, 1, 2}, X, sigma, 2000, seed++);
            EXPECT_EQ(mc.failures, 0);
            std::ostringstream key, value;  // for --gtest_output=xml
            key << (triangular ? "triangular" : "collinear") << "_z" << X.z();
            value << "rms/crlb " << mc.rms_mm / bound.rms_mm << ", reported/empirical trace "
                  << mc.mean_reported_trace / mc.covariance.trace();
            RecordProperty(key.str(), value.str());
            EXPECT_NEAR(mc.rms_mm / bound.rms_mm, 1.0, 0.10)
                << "z = " << X.z() << ": empirical " << mc.rms_mm << " mm, CRLB " << bound.rms_mm << " mm";
            EXPECT_NEAR(mc.mean_reported_trace / mc.covariance.trace(), 1.0, 0.15)
                << "z = " << X.z() << ": reported trace " << mc.mean_reported_trace << ", empirical "
                << mc.covariance.trace();
            // Sanity: the paper's hardware at 0.05 px gives tens of micrometres.
            EXPECT_LT(bound.rms_mm, 0.2);
        }
    }
}

TEST(Triangulation, ThreeViewsBeatEveryPair) {
    const double sigma = 0.05;
    const auto cams = makeSimulatedRig().cameras;
    for (const Eigen::Vector3d& X : {Eigen::Vector3d(0, 0, 700), Eigen::Vector3d(-200, 100, 1200)}) {
        const MonteCarlo tri = monteCarlo(cams, {0, 1, 2}, X, sigma, 2000, 99);
        const double tri_bound = cramerRaoBound(cams, X, sigma).rms_mm;
        for (const auto& pair : {std::vector<std::size_t>{0, 1}, {1, 2}, {0, 2}}) {
            const MonteCarlo bi = monteCarlo(cams, pair, X, sigma, 2000, 99);
            EXPECT_EQ(bi.failures, 0);
            std::ostringstream key, value;  // for --gtest_output=xml
            key << "z" << X.z() << "_pair" << pair[0] << pair[1];
            value << "three views " << tri.rms_mm << " mm, pair " << bi.rms_mm << " mm";
            RecordProperty(key.str(), value.str());
            EXPECT_LT(tri.rms_mm, bi.rms_mm) << "pair " << pair[0] << pair[1] << " at z = " << X.z();
            EXPECT_LT(tri_bound, cramerRaoBound(subset(cams, pair), X, sigma).rms_mm);
        }
    }
}

TEST(Triangulation, FailuresAreReportedNotThrown) {
    const auto cams = makeSimulatedRig().cameras;
    const Eigen::Vector3d X(10, 20, 900);
    auto obs = observe(cams, {0, 1, 2}, X);

    EXPECT_EQ(triangulate(cams, {}).status, TriangulationStatus::TOO_FEW_VIEWS);
    const TriangulatedPoint one = triangulate(cams, {obs[0]});
    EXPECT_EQ(one.status, TriangulationStatus::TOO_FEW_VIEWS);
    EXPECT_FALSE(one.ok());
    EXPECT_FALSE(one.message.empty());

    EXPECT_EQ(triangulate(cams, {obs[0], {7, obs[1].pixel}}).status, TriangulationStatus::INVALID_INPUT);
    EXPECT_EQ(triangulate(cams, {obs[0], obs[0]}).status, TriangulationStatus::INVALID_INPUT);
    EXPECT_EQ(triangulate(cams, {obs[0], {1, {NAN, 3.0}}}).status, TriangulationStatus::INVALID_INPUT);
    EXPECT_FALSE(triangulateLinear(cams, {obs[0]}).has_value());

    // A camera facing backwards: X is behind it, although its pixel is a valid image point.
    Intrinsics in = cams[1].intrinsics();
    const CameraModel back("back", in, Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                           Eigen::Vector3d(100, 0, 0));
    const std::vector<CameraModel> with_back = {cams[1], back};
    const TriangulatedPoint b = triangulate(with_back, {{0, cams[1].project(X)}, {1, back.project(X)}});
    EXPECT_EQ(b.status, TriangulationStatus::BEHIND_CAMERA) << b.message;
    EXPECT_NE(b.message.find("back"), std::string::npos) << b.message;

    // Two cameras sharing one optical centre: the depth along the ray is undetermined.
    const CameraModel twin = makeLookAtCamera("twin", in, Eigen::Vector3d::Zero(), Eigen::Vector3d(50, 0, 900));
    const std::vector<CameraModel> same_centre = {cams[1], twin};
    const TriangulatedPoint d = triangulate(same_centre, {{0, cams[1].project(X)}, {1, twin.project(X)}});
    EXPECT_EQ(d.status, TriangulationStatus::DEGENERATE) << d.message;
    EXPECT_FALSE(triangulateLinear(same_centre, {{0, cams[1].project(X)}, {1, twin.project(X)}}).has_value());

    // No iterations allowed: not converged, the linear estimate is still returned.
    TriangulationOptions none;
    none.max_iterations = 0;
    const TriangulatedPoint n = triangulate(cams, obs, none);
    EXPECT_EQ(n.status, TriangulationStatus::NOT_CONVERGED);
    EXPECT_FALSE(n.converged);
    EXPECT_LT((n.point - X).norm(), 1e-6);

    EXPECT_EQ(toString(TriangulationStatus::BEHIND_CAMERA), "behind_camera");
    EXPECT_FALSE(cramerRaoBound(with_back, X, 0.05).valid);
    EXPECT_FALSE(cramerRaoBound({cams[1]}, X, 0.05).valid);
}

TEST(Transfer, PairPredictsTheThirdViewOnTheCollinearRig) {
    const auto cams = makeSimulatedRig().cameras;
    for (const auto& X : workingVolumePoints(100, 5)) {
        const auto obs = observe(cams, {0, 1, 2}, X);
        const auto t = transferToThirdView(cams, obs[0], obs[1], 2);
        ASSERT_TRUE(t.has_value());
        EXPECT_LT((t->pixel - obs[2].pixel).norm(), 1e-6);
        EXPECT_LT((t->point - X).norm(), 1e-6);
        EXPECT_EQ(t->in_image, cams[2].isInImage(obs[2].pixel));
        const auto t2 = transferToThirdView(cams, obs[2], obs[0], 1);
        ASSERT_TRUE(t2.has_value());
        EXPECT_LT((t2->pixel - obs[1].pixel).norm(), 1e-6);
    }
    const auto obs = observe(cams, {0, 1}, {0, 0, 900});
    EXPECT_FALSE(transferToThirdView(cams, obs[0], obs[1], 1).has_value());  // third is one of the pair
    EXPECT_FALSE(transferToThirdView(cams, obs[0], obs[1], 5).has_value());
}
