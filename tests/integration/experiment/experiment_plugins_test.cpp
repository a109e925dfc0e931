// The simulated phantom experiment through the site's other patient-side plugins: registration by
// tracing the teeth (trace_registration) instead of touching the tube's fiducials, and the deviations
// measured as the paper measured them, from a post-operative CBCT of the drilled phantom
// (postop_evaluation), against the true drilled path.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "experiment_site.hpp"
#include "trident/experiment/experiment.hpp"
#include "trident/sdk/errors.hpp"

namespace {

using trident::experiment::ExperimentConfig;
using trident::experiment::ExperimentResult;

// Thousands of rendered 2048 x 1088 triplets: minutes in Release, far too long under the sanitizers
// (the libraries and plugins it runs are covered there by their own tests).
#ifdef TRIDENT_UNDER_SANITIZERS
#define SKIP_UNDER_SANITIZERS() GTEST_SKIP() << "the whole simulated experiment runs in the Release build only"
#else
#define SKIP_UNDER_SANITIZERS() (void)0
#endif

void print(const char* what, const ExperimentResult& r) {
    std::printf("%s: %d trials in %.1f s: entry %.3f +- %.3f (max %.3f) mm, exit %.3f +- %.3f (max %.3f) mm, "
                "angle %.2f +- %.2f (max %.2f) deg\n",
                what, r.entry.n, r.seconds, r.entry.mean, r.entry.std, r.entry.max, r.exit.mean, r.exit.std, r.exit.max,
                r.angle.mean, r.angle.std, r.angle.max);
}

}  // namespace

// The issue's targets for trace registration, operator on, over the default experiment's 10 trials:
// mean entry <= 0.35 mm, exit <= 0.40 mm, angle <= 0.9 deg. Measured (docs/accuracy.md): 0.143 / 0.150 mm /
// 0.45 deg with std 0.052 / 0.053 mm / 0.22 deg, i.e. standard errors of the mean 0.016 / 0.017 mm / 0.07 deg:
// the targets are 13, 15 and 6.6 standard errors above the measured means, and asserted as they stand.
TEST(ExperimentWithPlugins, TraceRegistrationMeetsTheTargets) {
    SKIP_UNDER_SANITIZERS();
    ExperimentConfig c;
    c.registration = "trace";
    ASSERT_TRUE(c.operator_on);
    const auto r = trident::experiment::runExperiment(c, {}, {}, &trident::test::experimentRoles());
    print("trace registration", r);
    const auto& step = r.steps.at("registration");
    EXPECT_EQ(step.at("method"), "trace");
    EXPECT_EQ(step.at("plugin"), "trace_registration");
    EXPECT_EQ(step.at("input_kind"), "trace");
    ASSERT_EQ(r.trials.size(), 10u);
    for (const auto& t : r.trials) {
        EXPECT_EQ(t.registration, "trace");
        ASSERT_TRUE(t.surface_rms_mm.has_value());
        // 0.1 mm tracing noise per axis (0.1 mm along the normal) and the tracker's: the surface RMS is that
        // noise, below the method's 0.3 mm limit.
        EXPECT_GT(*t.surface_rms_mm, 0.05);
        EXPECT_LT(*t.surface_rms_mm, 0.2);
        EXPECT_GE(t.points_used, 400);  // of 600, trimmed to 90 %
        EXPECT_GT(t.predicted_tre_mm, 0.0);
        // The trace registration at the apex: 0.05 mm in its own tests (surface_registration_test), plus the
        // instrument calibration's tip error here; the fiducial registration's true TRE is 0.01-0.14 mm.
        EXPECT_LT(t.true_tre_mm, 0.25) << "trial " << t.index + 1;
        EXPECT_TRUE(t.completed);
    }
    EXPECT_LE(r.entry.mean, 0.35);
    EXPECT_LE(r.exit.mean, 0.40);
    EXPECT_LE(r.angle.mean, 0.9);
}

// A site that offers no method of input kind "trace" is refused before anything is rendered, naming what
// the site offers.
TEST(ExperimentWithPlugins, TraceWithoutATraceMethodIsRefused) {
    auto site = trident::test::experimentSite();
    trident::kernel::DeviceSpec fiducial;
    fiducial.plugin = "fiducial_registration";
    site.roles.registration = {fiducial};
    trident::kernel::Session session(site);
    ExperimentConfig c;
    c.registration = "trace";
    try {
        (void)trident::experiment::runExperiment(c, {}, {}, &session.roles());
        FAIL() << "expected a refusal";
    } catch (const trident::ConfigError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("input kind 'trace'"), std::string::npos) << what;
        EXPECT_NE(what.find("fiducial_registration (input 'points')"), std::string::npos) << what;
    }
}

namespace {

// The post-op measurement is under test, not the calibrations: those ideal, fewer frames. The pre-op CBCT at
// 0.5 mm, where the evaluator's accuracy was measured (docs/evaluation.md): with the experiment's default
// 0.2 mm pre-op it refuses most pairs as level_jump (docs/accuracy.md).
ExperimentConfig postopQuick(int trials) {
    ExperimentConfig c;
    c.trials = trials;
    c.voxel_mm = 0.5;
    c.camera_calibration_ideal = true;
    c.instrument_calibration_ideal = true;
    c.touch_frames = 2;
    c.approach_frames = 20;
    c.drill_frames = 30;
    c.measure = "postop_ct";
    return c;
}

}  // namespace

// Measured vs true deviations. The evaluator's accuracy on phantom pairs (docs/evaluation.md, worst of its
// three cases): entry / apex within 0.09 / 0.10 mm of the truth, the axis within 0.65 deg. A deviation
// measured from points that far off differs from the true one by at most that much (triangle inequality),
// so the tolerances are 0.15 mm for entry and exit (0.1 mm and half as much again for the repositionings
// drawn here, which its own tests do not cover) and 1.0 deg for the angle. The evaluator refuses some of
// the repositionings (level_jump, trial 3 here): a refusal must be recorded with its reason, and most
// pairs must be measured.
TEST(ExperimentWithPlugins, PostopMeasurementAgreesWithTheTruePath) {
    SKIP_UNDER_SANITIZERS();
    const auto r = trident::experiment::runExperiment(postopQuick(3), {}, {}, &trident::test::experimentRoles());
    print("post-op CBCT, true path", r);
    ASSERT_TRUE(r.measurement.has_value());
    int accepted = 0;
    for (const auto& t : r.trials) {
        ASSERT_TRUE(t.measured.has_value());
        if (!t.measured->accepted) {
            std::printf("trial %d refused (%s): %s\n", t.index + 1, t.measured->refusal.c_str(),
                        t.measured->message.c_str());
            EXPECT_FALSE(t.measured->refusal.empty());
            EXPECT_FALSE(t.measured->message.empty());
            continue;
        }
        ++accepted;
        std::printf("trial %d: entry %.3f / %.3f, exit %.3f / %.3f mm, angle %.2f / %.2f deg (true / measured); "
                    "registration %.3f mm off the truth; %.1f s\n",
                    t.index + 1, t.entry_mm, t.measured->entry_mm, t.exit_mm, t.measured->exit_mm, t.angle_deg,
                    t.measured->angle_deg, t.measured->registration_error_mm, t.measured->seconds);
        EXPECT_NEAR(t.measured->entry_mm, t.entry_mm, 0.15) << "trial " << t.index + 1;
        EXPECT_NEAR(t.measured->exit_mm, t.exit_mm, 0.15) << "trial " << t.index + 1;
        EXPECT_NEAR(t.measured->angle_deg, t.angle_deg, 1.0) << "trial " << t.index + 1;
        EXPECT_LT(t.measured->entry_error_mm, 0.15);
        EXPECT_LT(t.measured->apex_error_mm, 0.15);
    }
    EXPECT_GE(accepted, 2);
    EXPECT_EQ(r.measurement->refused, 3 - accepted);
    EXPECT_EQ(r.measurement->entry_error.n, accepted);
    const auto j = trident::experiment::toJson(r);
    EXPECT_EQ(j.at("parameters").at("measure"), "postop_ct");
    EXPECT_TRUE(j.at("trials").at(0).at("measured").contains("difference"));
    EXPECT_TRUE(j.at("measured").at("error").contains("angle_deg"));
}

// An evaluation the evaluator refuses (here: metal above 10000 HU, more than CBCT can show, so no implant is
// found) is recorded per trial with its reason; the experiment goes on.
TEST(ExperimentWithPlugins, RefusedPostopEvaluationIsRecorded) {
    SKIP_UNDER_SANITIZERS();
    auto site = trident::test::experimentSite();
    trident::kernel::DeviceSpec evaluation;
    evaluation.plugin = "postop_evaluation";
    evaluation.config.params_json = R"({"metal_hu": 10000})";
    site.roles.postop_evaluation = evaluation;
    trident::kernel::Session session(site);
    const auto r = trident::experiment::runExperiment(postopQuick(1), {}, {}, &session.roles());
    ASSERT_EQ(r.trials.size(), 1u);
    ASSERT_TRUE(r.trials[0].measured.has_value());
    EXPECT_FALSE(r.trials[0].measured->accepted);
    EXPECT_FALSE(r.trials[0].measured->refusal.empty());
    EXPECT_FALSE(r.trials[0].measured->message.empty());
    std::printf("refused: %s: %s\n", r.trials[0].measured->refusal.c_str(), r.trials[0].measured->message.c_str());
    ASSERT_TRUE(r.measurement.has_value());
    EXPECT_EQ(r.measurement->refused, 1);
    EXPECT_GT(r.entry.n, 0);  // the true deviations are there all the same
    const auto j = trident::experiment::toJson(r);
    EXPECT_EQ(j.at("trials").at(0).at("measured").at("accepted"), false);
    EXPECT_FALSE(j.at("trials").at(0).at("measured").at("reason").get<std::string>().empty());
}
