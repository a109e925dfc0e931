// HU sampling through the volume geometry (x = origin + direction * diag(spacing) * ijk).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "block_volume.hpp"
#include "trident/planning/volume_sampling.hpp"
#include "trident/sdk/errors.hpp"

namespace pl = trident::planning;
using trident::test::makeVolume;

namespace {

Eigen::Matrix3d obliqueDirection() {
    return (Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()) *
            Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
}

double linearHu(const Eigen::Vector3d& x) { return 3.0 * x.x() - 2.0 * x.y() + 5.0 * x.z() + 100.0; }

}  // namespace

TEST(VolumeSampling, IndexAndLpsAreInverseOnAnObliqueAnisotropicGrid) {
    const auto v = makeVolume({8, 9, 10}, {0.3, 0.45, 0.7}, {-12.0, 4.0, 30.0}, obliqueDirection(), linearHu);
    const Eigen::Vector3d ijk(2.5, 7.25, 3.75);
    const Eigen::Vector3d x = pl::indexToLps(v, ijk);
    EXPECT_LT((pl::lpsToIndex(v, x) - ijk).norm(), 1e-12);
    // One step in k moves the point by spacing.z along the third direction column.
    const Eigen::Vector3d step = pl::indexToLps(v, ijk + Eigen::Vector3d::UnitZ()) - x;
    EXPECT_LT((step - 0.7 * v.direction.col(2)).norm(), 1e-12);
}

TEST(VolumeSampling, TrilinearIsExactOnALinearField) {
    // Trilinear interpolation reproduces a linear function, whatever the geometry, up to the int16 rounding
    // of the voxels (0.5 HU).
    const auto v = makeVolume({12, 10, 9}, {0.4, 0.5, 0.8}, {-3.0, 7.0, -20.0}, obliqueDirection(), linearHu);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int n = 0; n < 200; ++n) {
        const Eigen::Vector3d ijk(u(rng) * 11, u(rng) * 9, u(rng) * 8);
        const Eigen::Vector3d x = pl::indexToLps(v, ijk);
        const auto hu = pl::sampleHu(v, x);
        ASSERT_TRUE(hu.has_value());
        EXPECT_NEAR(*hu, linearHu(x), 0.5 + 1e-9);
    }
}

TEST(VolumeSampling, OutsideIsNothingAndTheOuterHalfVoxelIsClamped) {
    const auto v = makeVolume({4, 4, 4}, {1, 1, 1}, {0, 0, 0}, Eigen::Matrix3d::Identity(),
                              [](const Eigen::Vector3d& x) { return 10 * x.x(); });
    EXPECT_FALSE(pl::sampleHu(v, {-0.6, 1, 1}).has_value());
    EXPECT_FALSE(pl::sampleHu(v, {1, 1, 3.6}).has_value());
    EXPECT_FALSE(pl::insideVolume(v, {4.0, 0, 0}));
    ASSERT_TRUE(pl::sampleHu(v, {-0.4, 1, 1}).has_value());
    EXPECT_DOUBLE_EQ(*pl::sampleHu(v, {-0.4, 1, 1}), 0.0);
    EXPECT_DOUBLE_EQ(*pl::sampleHu(v, {3.4, 1, 1}), 30.0);
    EXPECT_DOUBLE_EQ(*pl::sampleHu(v, {1.5, 1, 1}), 15.0);
}

TEST(VolumeSampling, BadVolumesAreRefusedByName) {
    auto v = makeVolume({3, 3, 3}, {1, 1, 1}, {0, 0, 0}, Eigen::Matrix3d::Identity(),
                        [](const Eigen::Vector3d&) { return 0.0; }, "9.9.9");
    EXPECT_NO_THROW(pl::validateVolume(v));
    auto bad = v;
    bad.voxels.pop_back();
    try {
        pl::validateVolume(bad);
        FAIL() << "a short voxel array was accepted";
    } catch (const trident::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("9.9.9"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("26 voxels"), std::string::npos) << e.what();
    }
    bad = v;
    bad.spacing.y() = 0;
    EXPECT_THROW(pl::validateVolume(bad), trident::ConfigError);
    bad = v;
    bad.direction.col(2) = bad.direction.col(1);
    EXPECT_THROW(pl::validateVolume(bad), trident::ConfigError);
}
