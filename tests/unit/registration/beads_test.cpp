// Bead detection on small simulated volumes: 1.5 mm beads with partial-volume edges and noise at
// 0.2 mm voxels, plus bright distractors that must be rejected; centroids against the truth.
#include <gtest/gtest.h>

#include <cstdio>

#include "refused.hpp"
#include "simulated.hpp"
#include "trident/registration/beads.hpp"

using namespace trident;
using namespace trident::registration;
using trident::test::refusalOf;

namespace {

struct Scene {
    Volume volume;
    std::vector<Eigen::Vector3d> truth;  // bead centres, LPS mm
};

// Beads on a jittered grid (sub-voxel positions) and distractors around them.
Scene makeScene(std::mt19937& rng, const Eigen::Vector3d& spacing, const Eigen::Vector3d& origin,
                const Eigen::Matrix3d& direction, double noise_hu, bool distractors) {
    const Eigen::Vector3i dims(64, 64, 48);
    std::uniform_real_distribution<double> jitter(-0.3, 0.3);
    Scene s;
    std::vector<test::VolumeObject> objects;
    // Grid positions in voxel-index space, mapped to LPS.
    const auto lps = [&](double i, double j, double k) {
        return Eigen::Vector3d(origin + direction * Eigen::Vector3d(i, j, k).cwiseProduct(spacing));
    };
    for (double i : {14.0, 32.0, 50.0}) {
        for (double j : {14.0, 40.0}) {
            const Eigen::Vector3d c = lps(i, j, 16.0) + Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
            s.truth.push_back(c);
            objects.push_back(test::ball(c, 1.5));
        }
    }
    if (distractors) {  // a layer 3.6 mm above the beads, each well apart from the others
        const Eigen::Vector3d a = lps(8, 8, 34);
        objects.push_back(test::rod(a, a + Eigen::Vector3d(3.5, 2.0, 1.0), 0.8));  // wire / rod: elongated
        const Eigen::Vector3d p = lps(34, 8, 34);
        objects.push_back(test::box(p, p + Eigen::Vector3d(2.6, 2.6, 0.6)));       // plate: flat
        const Eigen::Vector3d q = lps(10, 30, 30);
        objects.push_back(test::box(q, q + Eigen::Vector3d(4.5, 4.5, 3.5), 2500)); // tooth-like block: too big
        objects.push_back(test::ball(lps(54, 20, 36), 0.5));                       // speck: too small
        objects.push_back(test::ball(lps(50, 44, 34), 3.0));                       // big ball: too large a bead
    }
    s.volume = test::renderVolume(dims, spacing, origin, direction, objects, 40.0, noise_hu, rng);
    return s;
}

// Each truth centre's nearest detected bead; the largest distance.
double worstError(const std::vector<Eigen::Vector3d>& truth, const std::vector<DetectedBead>& beads, double* rms = nullptr) {
    double worst = 0, s2 = 0;
    for (const auto& t : truth) {
        double best = 1e9;
        for (const auto& b : beads) best = std::min(best, (b.center_mm - t).norm());
        worst = std::max(worst, best);
        s2 += best * best;
    }
    if (rms) *rms = std::sqrt(s2 / static_cast<double>(truth.size()));
    return worst;
}

}  // namespace

TEST(BeadDetection, FindsEveryBeadWithSubVoxelCentroidsAndRejectsDistractors) {
    std::mt19937 rng(41);
    const auto s = makeScene(rng, Eigen::Vector3d::Constant(0.2), Eigen::Vector3d(-30, 10, 5), Eigen::Matrix3d::Identity(),
                             20.0, true);
    const auto d = detectBeads(s.volume);
    ASSERT_EQ(d.beads.size(), s.truth.size());
    double rms = 0;
    EXPECT_LT(worstError(s.truth, d.beads, &rms), 0.05) << "RMS " << rms;
    for (const auto& b : d.beads) {
        EXPECT_NEAR(b.equivalent_diameter_mm, 1.5, 0.15);
        EXPECT_GT(b.sphericity, 0.85);
        EXPECT_GT(b.peak_hu, 2900);
        EXPECT_GT(b.uncertainty_mm, 0.0);
        EXPECT_LT(b.uncertainty_mm, 0.05);
    }
    ASSERT_EQ(d.rejected.size(), 5u) << ::testing::PrintToString(d.rejected);
    const auto has = [&](const std::string& what) {
        return std::count_if(d.rejected.begin(), d.rejected.end(),
                             [&](const std::string& r) { return r.find(what) != std::string::npos; });
    };
    EXPECT_EQ(has("elongated") + has("not spherical"), 2) << ::testing::PrintToString(d.rejected);  // rod and plate
    const auto sized = std::count_if(d.rejected.begin(), d.rejected.end(), [](const std::string& r) {
        return r.find("too large") != std::string::npos || r.find("equivalent diameter") != std::string::npos;
    });
    EXPECT_EQ(sized, 3) << ::testing::PrintToString(d.rejected);  // block, speck, 3 mm ball
    for (const auto& r : d.rejected) EXPECT_EQ(r.rfind("blob at (", 0), 0u) << r;
}

TEST(BeadDetection, MapsCentresThroughAnObliqueAnisotropicGeometry) {
    std::mt19937 rng(42);
    const Eigen::Matrix3d dir = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    const auto s = makeScene(rng, Eigen::Vector3d(0.2, 0.18, 0.25), Eigen::Vector3d(100, -50, 300), dir, 20.0, false);
    const auto d = detectBeads(s.volume);
    ASSERT_EQ(d.beads.size(), s.truth.size()) << ::testing::PrintToString(d.rejected);
    EXPECT_LT(worstError(s.truth, d.beads), 0.05);
}

TEST(BeadDetection, TheUncertaintyEstimateCoversTheMeasuredError) {
    std::mt19937 rng(43);
    for (double noise : {20.0, 150.0}) {
        double s2 = 0, u2 = 0;
        int n = 0;
        for (int v = 0; v < 3; ++v) {
            const auto s = makeScene(rng, Eigen::Vector3d::Constant(0.2), Eigen::Vector3d::Zero(),
                                     Eigen::Matrix3d::Identity(), noise, false);
            const auto d = detectBeads(s.volume);
            ASSERT_EQ(d.beads.size(), s.truth.size());
            for (const auto& t : s.truth) {
                const auto it = std::min_element(d.beads.begin(), d.beads.end(), [&](const auto& a, const auto& b) {
                    return (a.center_mm - t).norm() < (b.center_mm - t).norm();
                });
                s2 += (it->center_mm - t).squaredNorm();
                u2 += it->uncertainty_mm * it->uncertainty_mm;
                ++n;
            }
        }
        const double measured = std::sqrt(s2 / n), estimated = std::sqrt(u2 / n);
        std::printf("noise %.0f HU: RMS centroid error %.4f mm, RMS uncertainty estimate %.4f mm\n", noise, measured, estimated);
        // The 1-sigma estimate is of the right size: neither optimistic nor wildly pessimistic.
        EXPECT_LT(measured, 1.5 * estimated) << "noise " << noise << ": measured " << measured << " estimated " << estimated;
        EXPECT_GT(measured, estimated / 4) << "noise " << noise << ": measured " << measured << " estimated " << estimated;
    }
}

TEST(BeadDetection, RejectsABeadCutByTheVolumeEdge) {
    std::mt19937 rng(44);
    const Eigen::Vector3i dims(30, 30, 30);
    const auto v = test::renderVolume(dims, Eigen::Vector3d::Constant(0.2), Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(),
                                      {test::ball(Eigen::Vector3d(0.3, 3, 3), 1.5), test::ball(Eigen::Vector3d(3, 3, 3), 1.5)},
                                      0.0, 20.0, rng);
    const auto d = detectBeads(v);
    ASSERT_EQ(d.beads.size(), 1u);
    EXPECT_LT((d.beads[0].center_mm - Eigen::Vector3d(3, 3, 3)).norm(), 0.05);
    ASSERT_EQ(d.rejected.size(), 1u);
    EXPECT_NE(d.rejected[0].find("volume edge"), std::string::npos) << d.rejected[0];
}

TEST(BeadDetection, RefusesAnInconsistentVolume) {
    Volume v;
    v.dims = Eigen::Vector3i(4, 4, 4);
    v.voxels.resize(10);
    auto e = refusalOf([&] { detectBeads(v); });
    EXPECT_NE(std::string(e.what()).find("10 voxels"), std::string::npos) << e.what();
    v.voxels.resize(64);
    v.spacing.z() = 0;
    e = refusalOf([&] { detectBeads(v); });
    EXPECT_EQ(e.reason(), RefusalReason::INVALID_INPUT);
    Volume empty;
    EXPECT_THROW(detectBeads(empty), RegistrationRefused);
}
