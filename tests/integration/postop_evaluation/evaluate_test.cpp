// Post-operative evaluation end to end on phantom pairs: a pre-op CBCT (0.5 mm, the whole jaw) and a
// post-op CBCT (0.4 mm, a 40 x 40 x 32 mm field of view around the lower right jaw, the patient
// repositioned by a few degrees and mm, titanium implant with metal streaks, its own noise), scored
// against the post-op generator's truth. Also the refusals: no overlap, another patient, a wildly
// wrong start, implant missing.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "trident/phantom/postop.hpp"
#include "trident/postop_evaluation/evaluate.hpp"
#include "trident/postop_evaluation/figures.hpp"

using namespace trident;
using namespace trident::postop_evaluation;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

const phantom::Phantom& preop() {
    static const phantom::Phantom p = phantom::generateJawPhantom({1, 0.5, 20.0});
    return p;
}

ImplantPlan plan() {
    const auto& t = preop().truth;
    ImplantPlan p;
    p.series_uid = t.series_uid;
    p.implant = {"test", "4.0x10", 4.0, 10.0};
    p.entry_mm = t.site46_crest_mm;
    p.apex_mm = t.site46_crest_mm + 10.0 * t.site46_axis;
    return p;
}

struct Case {
    const char* name;
    Eigen::Vector3d entry_offset;  // actual entry - planned entry (pre-op frame)
    double tilt_deg, tilt_azimuth_deg;
    Eigen::Vector3d rot_deg, shift_mm;  // patient repositioning (postop_to_preop)
    std::uint64_t seed;
};

phantom::PostopPhantom postop(const Case& c, phantom::PostopContent content = phantom::PostopContent::TITANIUM_IMPLANT,
                              double anatomy_scale = 1.0) {
    const ImplantPlan p = plan();
    const Eigen::Vector3d axis = (p.apex_mm - p.entry_mm).normalized();
    const Eigen::Vector3d tilt_axis =
        Eigen::AngleAxisd(c.tilt_azimuth_deg * kDeg, axis) * axis.cross(Eigen::Vector3d::UnitX()).normalized();
    const Eigen::Vector3d dir = Eigen::AngleAxisd(c.tilt_deg * kDeg, tilt_axis) * axis;
    const Eigen::Vector3d entry = p.entry_mm + c.entry_offset;
    phantom::PostopOptions o;
    o.seed = c.seed;
    o.content = content;
    o.anatomy_scale = anatomy_scale;
    o.postop_to_preop = phantom::rigidFromEuler(c.rot_deg.x(), c.rot_deg.y(), c.rot_deg.z(), c.shift_mm);
    // The scanner centres its small field of view roughly on the implant region (2 mm off).
    o.fov_centre_mm = o.postop_to_preop.inverse() * (p.entry_mm + Eigen::Vector3d(2.0, -1.0, -5.0));
    return phantom::generatePostopPhantom({}, {entry, entry + 10.0 * dir, 4.0}, o);
}

const std::vector<Case>& cases() {
    static const std::vector<Case> c{
        {"tilted_3deg", {0.6, -0.4, 0.2}, 3.0, 30.0, {3.0, -2.0, 4.0}, {2.5, -1.5, 3.0}, 11},
        {"shifted_1mm", {-0.9, 0.5, -0.3}, 5.0, 200.0, {-4.0, 3.0, -2.0}, {-3.0, 2.0, -2.0}, 12},
        {"on_plan", {0.1, 0.1, 0.0}, 1.0, 100.0, {2.0, 4.0, -5.0}, {1.0, 4.0, 1.5}, 13},
    };
    return c;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

RefusalReason refusalOf(const Volume& pre, const Volume& post, const ImplantPlan& p, const EvaluationOptions& o) {
    try {
        const Evaluation e = evaluate(pre, post, p, o);
        ADD_FAILURE() << "expected a refusal; accepted with metric " << e.registration.metric << ", last level motion "
                      << e.registration.quality.last_level_motion_mm << " mm, restarts " << e.registration.quality.restarts;
    } catch (const EvaluationRefused& e) {
        std::printf("refused (%s): %s\n", std::string(toString(e.reason())).c_str(), e.what());
        return e.reason();
    }
    return RefusalReason::INVALID_INPUT;
}

}  // namespace

// Tolerances. Registration: MI on a 40 mm field of view with ~64k random samples at full resolution
// (0.4 mm voxels, 20-30 HU noise) settles within a few hundredths of a voxel in translation and
// ~0.05 deg in rotation; at the implant, within 20 mm of the rotation centre, that is < 0.1 mm, and
// 0.25 mm (about half a voxel) leaves room for the metal-masked region around the implant, which
// is where the error is measured. Implant: the ends and axis are fitted sub-voxel (< 0.2 mm,
// tests/unit/postop_evaluation), so entry/apex against the truth in the pre-op frame get
// 0.25 + 0.2 mm, and the angle 1 deg (0.45 mm over the 10 mm implant would be 2.6 deg at worst;
// the axis is fitted over all of the implant's surface, which does much better).
TEST(postop_evaluation, DeviationsAgainstTheTruth) {
    const ImplantPlan p = plan();
    for (const Case& c : cases()) {
        const phantom::PostopPhantom post = postop(c);
        const auto t0 = std::chrono::steady_clock::now();
        const Evaluation e = evaluate(preop().volume, post.volume, p);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const auto& truth = post.truth;
        const Eigen::Isometry3d est = e.registration.postop_to_preop.matrix();
        const double reg_entry = (est * truth.entry_postop_mm - truth.entry_preop_mm).norm();
        const double reg_apex = (est * truth.apex_postop_mm - truth.apex_preop_mm).norm();
        const double entry_err = (e.actual_entry_mm - truth.entry_preop_mm).norm();
        const double apex_err = (e.actual_apex_mm - truth.apex_preop_mm).norm();
        const double angle_err = angleDeg(e.actual_apex_mm - e.actual_entry_mm, truth.apex_preop_mm - truth.entry_preop_mm);
        const deviation::Deviation true_dev =
            deviation::computeDeviation(p.entry_mm, p.apex_mm, truth.entry_preop_mm, truth.apex_preop_mm);
        std::printf("%s: %.1f s, metric %.3f, %d iterations, registration error at entry %.3f / apex %.3f mm; "
                    "entry %.3f mm, apex %.3f mm, angle %.3f deg off the truth; En %.2f (true %.2f), Ex %.2f (%.2f), "
                    "An %.2f (%.2f); fit rms %.3f mm\n",
                    c.name, seconds, e.registration.metric, e.registration.iterations, reg_entry, reg_apex, entry_err,
                    apex_err, angle_err, e.deviation.entry_mm, true_dev.entry_mm, e.deviation.exit_mm, true_dev.exit_mm,
                    e.deviation.angle_deg, true_dev.angle_deg, e.implant.fit_rms_mm);
        EXPECT_LT(reg_entry, 0.25) << c.name;
        EXPECT_LT(reg_apex, 0.25) << c.name;
        EXPECT_LT(entry_err, 0.45) << c.name;
        EXPECT_LT(apex_err, 0.45) << c.name;
        EXPECT_LT(angle_err, 1.0) << c.name;
        EXPECT_NEAR(e.deviation.angle_deg, true_dev.angle_deg, 1.0) << c.name;
        EXPECT_TRUE(e.registration.quality.converged);
#ifdef TRIDENT_UNDER_SANITIZERS
        std::printf("under sanitizers: only the first case\n");
        break;  // one case is enough under sanitizers (each takes minutes there)
#endif
    }
}

TEST(postop_evaluation, JsonAndFigures) {
    const ImplantPlan p = plan();
    const phantom::PostopPhantom post = postop(cases()[0]);
    const Evaluation e = evaluate(preop().volume, post.volume, p);
    const nlohmann::json j = toJson(e);
    for (const char* key : {"entry_mm", "exit_mm", "angle_deg", "depth_mm", "actual", "planned", "registration", "implant"}) {
        EXPECT_TRUE(j.contains(key)) << key;
    }
    EXPECT_EQ(j["registration"]["postop_to_preop"].size(), 16u);
    EXPECT_DOUBLE_EQ(j["registration"]["postop_to_preop"][15].get<double>(), 1.0);
    EXPECT_EQ(j["planned"]["entry"][0].get<double>(), p.entry_mm.x());
    EXPECT_GT(j["implant"]["voxels"].get<int>(), 1000);
    const auto dir = std::filesystem::path(TRIDENT_BINARY_DIR) / "tests" / "postop_figures";
    const auto names = writeFigures(preop().volume, post.volume, p, e, dir);
    ASSERT_EQ(names.size(), 4u);
    for (const auto& n : names) EXPECT_GT(std::filesystem::file_size(dir / n), 10000u) << n;
}

TEST(postop_evaluation, RefusesNoOverlap) {
    const phantom::PostopPhantom post = postop(cases()[0]);
    EvaluationOptions o;
    o.registration.initial_postop_to_preop =
        RigidTransform(kPostopFrame, frames::kImage,
                       Eigen::Translation3d(90.0, 0.0, 0.0) * post.truth.postop_to_preop);
    EXPECT_EQ(refusalOf(preop().volume, post.volume, plan(), o), RefusalReason::SMALL_OVERLAP);
}

TEST(postop_evaluation, RefusesAnotherPatient) {
    const phantom::PostopPhantom post = postop(cases()[0], phantom::PostopContent::TITANIUM_IMPLANT, 1.25);
    const RefusalReason r = refusalOf(preop().volume, post.volume, plan(), {});
    EXPECT_TRUE(r == RefusalReason::POOR_METRIC || r == RefusalReason::LEVEL_JUMP || r == RefusalReason::NOT_CONVERGED)
        << toString(r);
}

// A start far off must never give a wrong answer silently: recovered (the registration error at the
// implant within the tolerance above) or refused. Upside down (180 degrees) it must be refused.
TEST(postop_evaluation, WrongStartRecoversOrIsRefused) {
    const phantom::PostopPhantom post = postop(cases()[0]);
    const Eigen::Vector3d c = post.volume.origin +
                              0.5 * (post.volume.dims - Eigen::Vector3i::Ones()).cast<double>().cwiseProduct(post.volume.spacing);
    for (const double deg : {50.0, 180.0}) {
        // `deg` about the field of view's centre and 6 mm off.
        EvaluationOptions o;
        o.registration.initial_postop_to_preop = RigidTransform(
            kPostopFrame, frames::kImage,
            post.truth.postop_to_preop * Eigen::Translation3d(c + Eigen::Vector3d(4.0, -4.0, 2.0)) *
                Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d(1.0, 0.2, 0.3).normalized()) * Eigen::Translation3d(-c));
        try {
            const Evaluation e = evaluate(preop().volume, post.volume, plan(), o);
            const double err = (e.registration.postop_to_preop.matrix() * post.truth.entry_postop_mm - post.truth.entry_preop_mm).norm();
            std::printf("%.0f deg off: recovered, registration error at the entry %.3f mm\n", deg, err);
            EXPECT_LT(err, 0.25);
            EXPECT_NE(deg, 180.0) << "an upside-down start must be refused";
        } catch (const EvaluationRefused& e) {
            std::printf("%.0f deg off: refused (%s): %s\n", deg, std::string(toString(e.reason())).c_str(), e.what());
            EXPECT_NE(e.reason(), RefusalReason::INVALID_INPUT);
        }
    }
}

TEST(postop_evaluation, RefusesAMissingImplant) {
    const phantom::PostopPhantom post = postop(cases()[0], phantom::PostopContent::NOTHING);
    EXPECT_EQ(refusalOf(preop().volume, post.volume, plan(), {}), RefusalReason::IMPLANT_NOT_FOUND);
}
