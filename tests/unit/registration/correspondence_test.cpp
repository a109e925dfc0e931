// Correspondence search when the order of the tracker points is unknown: pairwise distances are
// rigid-invariant, so triplet hypotheses recover the permutation; symmetric layouts are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "refused.hpp"
#include "simulated.hpp"
#include "trident/registration/paired.hpp"

using namespace trident;
using namespace trident::registration;
using trident::test::refusalOf;

namespace {

}  // namespace

TEST(Correspondence, RecoversTheOrderOfShuffledNoisyPoints) {
    std::mt19937 rng(31);
    const auto image = test::eightFiducials();
    for (int trial = 0; trial < 50; ++trial) {
        const Eigen::Isometry3d t = test::randomRigid(rng);
        std::vector<int> perm(image.size());
        std::iota(perm.begin(), perm.end(), 0);
        std::shuffle(perm.begin(), perm.end(), rng);
        // moving[perm[i]] is fixed point i.
        std::vector<Eigen::Vector3d> moving(image.size());
        for (std::size_t i = 0; i < image.size(); ++i) {
            moving[static_cast<std::size_t>(perm[i])] = t.inverse() * image[i] + test::noise3(rng, 0.25);
        }
        const auto r = registerPoints(image, moving, {}, {});
        EXPECT_EQ(r.correspondence, perm);
        EXPECT_LT(r.fre_rms_mm, 0.6);
        for (const auto& p : image) EXPECT_LT((r.moving_to_fixed.applyToPoint(t.inverse() * p) - p).norm(), 1.0);
    }
}

TEST(Correspondence, KeepsTheRightPairsAroundAnOutlierAndFlagsIt) {
    std::mt19937 rng(32);
    const auto image = test::eightFiducials();
    const Eigen::Isometry3d t = test::randomRigid(rng);
    std::vector<int> perm = {3, 7, 0, 5, 1, 6, 2, 4};
    std::vector<Eigen::Vector3d> moving(image.size());
    for (std::size_t i = 0; i < image.size(); ++i) {
        moving[static_cast<std::size_t>(perm[i])] = t.inverse() * image[i] + test::noise3(rng, 0.1);
    }
    moving[5] += Eigen::Vector3d(3, 2, -2);  // fixed point 3 (perm[3] == 5) was touched badly
    PairedOptions o;
    o.fle_mm = 0.15;
    const auto r = registerPoints(image, moving, {}, o);
    auto kept = perm;
    kept[3] = -1;  // excluded from the fit
    EXPECT_EQ(r.correspondence, kept);
    ASSERT_EQ(r.outliers.size(), 1u);
    EXPECT_EQ(r.outliers[0].fixed_index, 3);
    EXPECT_EQ(r.outliers[0].moving_index, 5);
    EXPECT_NE(r.outliers[0].reason.find("fiducial 4"), std::string::npos) << r.outliers[0].reason;
}

TEST(Correspondence, RefusesASymmetricLayout) {
    // A square: four rotations fit equally well.
    const std::vector<Eigen::Vector3d> square = {{0, 0, 0}, {20, 0, 0}, {20, 20, 0}, {0, 20, 0}};
    const auto e = refusalOf([&] { registerPoints(square, square, {}, {}); });
    EXPECT_EQ(e.reason(), RefusalReason::AMBIGUOUS);
    EXPECT_NE(std::string(e.what()).find("ambiguous"), std::string::npos);
}

TEST(Correspondence, RefusesPointSetsThatDoNotMatch) {
    std::mt19937 rng(33);
    std::uniform_real_distribution<double> u(-40, 40);
    std::vector<Eigen::Vector3d> a, b;
    for (int i = 0; i < 6; ++i) {
        a.emplace_back(u(rng), u(rng), u(rng));
        b.emplace_back(u(rng) * 3, u(rng) * 3, u(rng) * 3);
    }
    const auto e = refusalOf([&] { registerPoints(a, b, {}, {}); });
    EXPECT_EQ(e.reason(), RefusalReason::NO_CORRESPONDENCE);
}

TEST(Correspondence, FindsASubsetAmongExtraPoints) {
    std::mt19937 rng(34);
    const auto layout = test::eightFiducials();
    const Eigen::Isometry3d t = test::randomRigid(rng);
    std::vector<Eigen::Vector3d> detected;
    std::uniform_real_distribution<double> u(-30, 30);
    for (int i = 0; i < 5; ++i) detected.push_back(t * Eigen::Vector3d(u(rng), u(rng), u(rng)));  // false beads
    std::vector<int> where(layout.size());
    for (std::size_t i = 0; i < layout.size(); ++i) {
        where[i] = static_cast<int>(detected.size());
        detected.push_back(t * layout[i] + test::noise3(rng, 0.05));
    }
    const auto c = findCorrespondence(layout, detected, 1.0, 0.5);
    EXPECT_EQ(c.matched, 8);
    EXPECT_EQ(c.moving_index, where);
    EXPECT_FALSE(c.ambiguous);
    EXPECT_LT(c.rms_mm, 0.15);
}
