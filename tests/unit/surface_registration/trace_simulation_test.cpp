// The held-out trace simulator against the phantom's volume: its surface points lie on the painted
// enamel boundary (checked on the voxels, not on any extracted surface).
#include <gtest/gtest.h>

#include "phantom_fixture.hpp"
#include "trident/phantom/trace.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::phantom {
namespace {

using surface_registration::test::sharedJaw;

std::int16_t voxelAt(const trident::Volume& v, const Eigen::Vector3d& x) {
    const Eigen::Vector3d ijk = (v.direction * v.spacing.asDiagonal()).inverse() * (x - v.origin);
    const Eigen::Vector3i r = ijk.array().round().cast<int>();
    if ((r.array() < 0).any() || (r.array() >= v.dims.array()).any()) return -1000;
    return v.voxels[static_cast<std::size_t>(r.x() + v.dims.x() * (r.y() + v.dims.y() * r.z()))];
}

TEST(TraceSimulation, PointsLieOnThePaintedEnamel) {
    const auto& s = sharedJaw();
    TraceSimulationOptions o;
    o.teeth = {47, 45, 44, 43, 33};
    o.noise_mm = 0.0;
    const SimulatedTrace t = simulateTrace(s.truth, o);
    ASSERT_EQ(t.surface_image.size(), 750u);
    // One voxel inside along the normal is enamel, one voxel outside is air (allowing for the
    // nearest-voxel lookup at the rims).
    const double v = s.volume.spacing.x();
    int inside = 0, outside = 0;
    for (std::size_t i = 0; i < t.surface_image.size(); ++i) {
        inside += voxelAt(s.volume, t.surface_image[i] - v * t.normal_image[i]) > 2150;
        outside += voxelAt(s.volume, t.surface_image[i] + v * t.normal_image[i]) < 0;
        EXPECT_LT((t.points_reference[i] - t.surface_image[i]).norm(), 1e-9);  // identity pose, no noise
    }
    EXPECT_GT(inside, 0.97 * 750);
    EXPECT_GT(outside, 0.97 * 750);
}

TEST(TraceSimulation, PoseNoiseLandmarksAndDeterminism) {
    const auto& truth = sharedJaw().truth;
    TraceSimulationOptions o;
    o.seed = 7;
    o.reference_to_image = randomPose(7);
    o.outlier_fraction = 0.1;
    const SimulatedTrace a = simulateTrace(truth, o), b = simulateTrace(truth, o);
    ASSERT_EQ(a.points_reference.size(), 600u);
    EXPECT_EQ(a.points_reference, b.points_reference);
    double sum2 = 0.0;
    int inliers = 0, outliers = 0;
    for (std::size_t i = 0; i < a.points_reference.size(); ++i) {
        const double d = (o.reference_to_image * a.points_reference[i] - a.surface_image[i]).norm();
        if (a.outlier[i]) {
            ++outliers;
            EXPECT_GT(d, 1.0);
        } else {
            ++inliers;
            sum2 += d * d;
        }
    }
    EXPECT_NEAR(std::sqrt(sum2 / inliers), 0.1 * std::sqrt(3.0), 0.02);  // 0.1 mm per axis
    EXPECT_NEAR(outliers, 60, 25);
    ASSERT_EQ(a.landmarks_image.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_LT((o.reference_to_image * a.landmarks_reference[k] - a.landmarks_image[k]).norm(), 2.5);
    }
    o.seed = 8;
    EXPECT_NE(simulateTrace(truth, o).points_reference, a.points_reference);
}

TEST(TraceSimulation, FlatModeAndAbsentTeeth) {
    const auto& truth = sharedJaw().truth;
    TraceSimulationOptions o;
    o.flat = true;
    o.teeth = {45};
    o.noise_mm = 0.0;
    const SimulatedTrace t = simulateTrace(truth, o);
    for (const auto& n : t.normal_image) EXPECT_NEAR(n.z(), 1.0, 1e-9);
    for (const auto& p : t.surface_image) EXPECT_NEAR(p.z(), 6.5, 1e-9);
    o.teeth = {46};  // the missing tooth
    EXPECT_THROW(simulateTrace(truth, o), ConfigError);
}

}  // namespace
}  // namespace trident::phantom
