// The implant finder on post-op phantoms with a known implant (no registration involved: the plan is
// given in post-op coordinates): ends and axis against the truth, and its refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "trident/phantom/postop.hpp"
#include "trident/postop_evaluation/implant.hpp"
#include "trident/postop_evaluation/refusal.hpp"

using namespace trident;
using namespace trident::postop_evaluation;

namespace {

struct Scan {
    phantom::PostopPhantom post;
    Eigen::Vector3d plan_entry, plan_apex;  // post-op frame
};

// A 10 mm x 4 mm implant tilted 4 degrees off a plan that is itself 0.8 mm away.
Scan scan(phantom::PostopContent content, double voxel_mm) {
    const phantom::Phantom pre = phantom::generateJawPhantom({1, 0.5, 0.0});
    const Eigen::Vector3d entry = pre.truth.site46_crest_mm + Eigen::Vector3d(0.5, -0.6, 0.1);
    const Eigen::Vector3d dir = Eigen::AngleAxisd(4.0 * std::numbers::pi / 180, Eigen::Vector3d::UnitY()) * pre.truth.site46_axis;
    phantom::PostopOptions o;
    o.voxel_mm = voxel_mm;
    o.content = content;
    o.postop_to_preop = phantom::rigidFromEuler(1.0, 2.0, -3.0, Eigen::Vector3d(1, 2, -1));
    o.fov_centre_mm = o.postop_to_preop.inverse() * (pre.truth.site46_crest_mm + Eigen::Vector3d(0, 0, -6));
    o.fov_size_mm = Eigen::Vector3d(24, 24, 24);
    Scan s{phantom::generatePostopPhantom({}, {entry, entry + 10.0 * dir, 4.0}, o), {}, {}};
    const Eigen::Isometry3d to_post = o.postop_to_preop.inverse();
    s.plan_entry = to_post * pre.truth.site46_crest_mm;
    s.plan_apex = to_post * (pre.truth.site46_crest_mm + 10.0 * pre.truth.site46_axis);
    return s;
}

ImplantSpec spec(double d = 4.0, double l = 10.0) { return {"test", "t", d, l}; }

}  // namespace

// Tolerance: the ends are half-maximum crossings of a profile averaged over 7 lines and ~60 noisy
// voxels (30 HU noise against a 3400 HU step); the ramp is one voxel (0.4 mm) wide, so the
// crossing's noise is well below 0.05 mm and its bias from the supersampled (box-filtered) edge is
// below 0.1 mm. Streaks lie outside the metal. 0.2 mm (half a voxel) leaves room for the
// trilinear interpolation of an oblique edge.
TEST(postop_find_implant, EndsAndAxisSubVoxel) {
    for (const double voxel : {0.4, 0.5}) {
        const Scan s = scan(phantom::PostopContent::TITANIUM_IMPLANT, voxel);
        const FoundImplant f = findImplant(s.post.volume, s.plan_entry, s.plan_apex, spec());
        const auto& t = s.post.truth;
        const double angle = std::acos(std::clamp((f.apex_mm - f.entry_mm).normalized().dot(
                                                      (t.apex_postop_mm - t.entry_postop_mm).normalized()), -1.0, 1.0)) *
                             180.0 / std::numbers::pi;
        std::printf("voxel %.1f: entry %.3f mm, apex %.3f mm, angle %.3f deg, diameter %.3f, fit rms %.3f mm, %d voxels\n",
                    voxel, (f.entry_mm - t.entry_postop_mm).norm(), (f.apex_mm - t.apex_postop_mm).norm(), angle,
                    f.diameter_mm, f.fit_rms_mm, f.voxels);
        EXPECT_LT((f.entry_mm - t.entry_postop_mm).norm(), 0.2);
        EXPECT_LT((f.apex_mm - t.apex_postop_mm).norm(), 0.2);
        EXPECT_LT(angle, 1.0);
        EXPECT_NEAR(f.diameter_mm, 4.0, 0.2);
        EXPECT_LT(f.fit_rms_mm, 0.3);
    }
}

TEST(postop_find_implant, RefusesWhenNoImplantIsThere) {
    for (const auto content : {phantom::PostopContent::NOTHING, phantom::PostopContent::DRILLED_CHANNEL}) {
        const Scan s = scan(content, 0.5);
        try {
            findImplant(s.post.volume, s.plan_entry, s.plan_apex, spec());
            FAIL() << "expected a refusal";
        } catch (const EvaluationRefused& e) {
            EXPECT_EQ(e.reason(), RefusalReason::IMPLANT_NOT_FOUND) << e.what();
        }
    }
}

TEST(postop_find_implant, RefusesSomethingThatIsNotThePlannedImplant) {
    const Scan s = scan(phantom::PostopContent::TITANIUM_IMPLANT, 0.5);
    for (const ImplantSpec& wrong : {spec(6.0, 10.0), spec(4.0, 13.0)}) {
        try {
            findImplant(s.post.volume, s.plan_entry, s.plan_apex, wrong);
            FAIL() << "expected a refusal";
        } catch (const EvaluationRefused& e) {
            EXPECT_EQ(e.reason(), RefusalReason::NOT_AN_IMPLANT) << e.what();
        }
    }
}
