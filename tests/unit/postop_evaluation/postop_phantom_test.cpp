// The post-op phantom generator against its own truth: the implant where the truth says, in the
// post-op frame; the anatomy moved by postop_to_preop; the options checked.
#include <gtest/gtest.h>

#include "trident/phantom/postop.hpp"
#include "trident/sdk/errors.hpp"

using namespace trident;
using namespace trident::phantom;

namespace {

double at(const Volume& v, const Eigen::Vector3d& p) {
    const Eigen::Vector3i ijk = ((p - v.origin).cwiseQuotient(v.spacing)).array().round().cast<int>();
    return v.voxels[static_cast<std::size_t>(ijk.x() + v.dims.x() * (ijk.y() + v.dims.y() * ijk.z()))];
}

ImplantPlacement placement(const PhantomTruth& t) {
    return {t.site46_crest_mm, t.site46_crest_mm + 10.0 * t.site46_axis, 4.0};
}

}  // namespace

TEST(postop_phantom, ImplantAndAnatomyWhereTheTruthSays) {
    const Phantom pre = generateJawPhantom({1, 0.5, 0.0});
    PostopOptions o;
    o.noise_hu = 0.0;
    o.streak_hu = 0.0;
    o.postop_to_preop = rigidFromEuler(2.0, -3.0, 4.0, Eigen::Vector3d(1.5, -2.0, 2.5));
    o.fov_centre_mm = o.postop_to_preop.inverse() * pre.truth.site46_crest_mm + Eigen::Vector3d(0, 0, -6);
    o.fov_size_mm = Eigen::Vector3d(24, 24, 24);
    const PostopPhantom post = generatePostopPhantom({}, placement(pre.truth), o);
    const PostopTruth& t = post.truth;
    EXPECT_TRUE((t.entry_postop_mm - o.postop_to_preop.inverse() * t.entry_preop_mm).norm() < 1e-9);
    // Titanium on the axis in the middle, bone 1 mm outside the implant surface at mid-depth.
    const Eigen::Vector3d mid = 0.5 * (t.entry_postop_mm + t.apex_postop_mm);
    EXPECT_NEAR(at(post.volume, mid), kTitaniumHu, 1.0);
    const Eigen::Vector3d radial = (t.apex_postop_mm - t.entry_postop_mm).cross(Eigen::Vector3d::UnitX()).normalized();
    EXPECT_NEAR(at(post.volume, mid + 3.0 * radial), kCancellousHu, 60.0);
    // The cortical crest 3 mm mesial of the implant, moved by the transform.
    const Eigen::Vector3d crest = pre.truth.site46_crest_mm + Eigen::Vector3d(0, 0, -0.8);
    EXPECT_GT(at(post.volume, o.postop_to_preop.inverse() * (crest + Eigen::Vector3d(0, 0, 0))), 1000.0);
    EXPECT_EQ(post.volume.spacing, Eigen::Vector3d::Constant(0.4));
    EXPECT_FALSE(post.volume.series_uid.empty());
}

TEST(postop_phantom, NothingLeavesTheSiteBone) {
    const Phantom pre = generateJawPhantom({1, 0.5, 0.0});
    PostopOptions o;
    o.noise_hu = 0.0;
    o.content = PostopContent::NOTHING;
    o.fov_centre_mm = pre.truth.site46_crest_mm + Eigen::Vector3d(0, 0, -6);
    o.fov_size_mm = Eigen::Vector3d(16, 16, 16);
    const PostopPhantom post = generatePostopPhantom({}, placement(pre.truth), o);
    EXPECT_NEAR(at(post.volume, pre.truth.site46_crest_mm + Eigen::Vector3d(0, 0, -5)), kCancellousHu, 30.0);
}

TEST(postop_phantom, RefusesBadOptions) {
    const Phantom pre = generateJawPhantom({1, 0.5, 0.0});
    PostopOptions o;
    o.voxel_mm = 0.01;
    EXPECT_THROW(generatePostopPhantom({}, placement(pre.truth), o), ConfigError);
    o = {};
    o.postop_to_preop.linear() *= 1.1;
    EXPECT_THROW(generatePostopPhantom({}, placement(pre.truth), o), ConfigError);
    ImplantPlacement p = placement(pre.truth);
    p.apex_mm = p.entry_mm;
    EXPECT_THROW(generatePostopPhantom({}, p, {}), ConfigError);
}
