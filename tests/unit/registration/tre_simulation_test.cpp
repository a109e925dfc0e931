// Against simulated truth: the measured RMS TRE over many random trials follows Fitzpatrick's
// prediction as FLE is swept, and head motion between fiducial touches does not change the result
// when every touch is expressed in the reference template frame.
#include <gtest/gtest.h>

#include <cstdio>

#include "simulated.hpp"
#include "trident/registration/paired.hpp"

using namespace trident;
using namespace trident::registration;

namespace {

// Implant sites in the image frame: a molar, a premolar and an incisor region, below the tube.
const std::vector<Eigen::Vector3d> kTargets = {{-22, 10, -15}, {14, 24, -12}, {0, 32, -20}};

// The plain least-squares fit that Fitzpatrick's formula describes: pairs as given, nothing excluded,
// no limits.
PairedOptions plainFit(double fle_mm) {
    PairedOptions o;
    o.fle_mm = fle_mm;
    o.ordered = true;
    o.outlier_factor = 1e9;
    o.max_fre_mm = o.max_fiducial_error_mm = 1e3;
    return o;
}

}  // namespace

TEST(TreSimulation, MeasuredRmsTreFollowsThePredictionAsFleIsSwept) {
    std::mt19937 rng(2024);
    const auto image = test::uTubeFiducials();
    const std::size_t n = image.size();
    const int trials = 1500;
    for (double fle : {0.1, 0.3, 1.0}) {
        // FLE of a pair = sqrt(FLE_image^2 + FLE_tracker^2); split evenly between the two sides.
        const double side = fle / std::sqrt(2.0);
        std::vector<double> sum2(kTargets.size(), 0.0);
        double fre2 = 0.0;
        std::vector<double> predicted;
        for (int t = 0; t < trials; ++t) {
            const Eigen::Isometry3d ref_to_image = test::randomRigid(rng);
            std::vector<Eigen::Vector3d> fixed, moving;
            for (const auto& p : image) {
                fixed.push_back(p + test::noise3(rng, side));
                moving.push_back(ref_to_image.inverse() * (p + test::noise3(rng, side)));
            }
            const auto r = registerPoints(fixed, moving, kTargets, plainFit(fle));
            if (t == 0) predicted = r.predicted_tre_mm;
            for (std::size_t k = 0; k < kTargets.size(); ++k) {
                const Eigen::Vector3d target_ref = ref_to_image.inverse() * kTargets[k];
                sum2[k] += (r.moving_to_fixed.applyToPoint(target_ref) - kTargets[k]).squaredNorm();
            }
            fre2 += r.fre_rms_mm * r.fre_rms_mm;
        }
        for (std::size_t k = 0; k < kTargets.size(); ++k) {
            // The prediction depends only on the true layout to first order; use it noise-free.
            const double expected = predictTre(image, kTargets[k], fle);
            EXPECT_NEAR(predicted[k], expected, 0.1 * expected);  // from the noisy fiducials
            const double measured = std::sqrt(sum2[k] / trials);
            std::printf("FLE %.2f mm, target %zu: RMS TRE measured %.4f mm, predicted %.4f mm (ratio %.3f)\n", fle, k,
                        measured, expected, measured / expected);
            EXPECT_NEAR(measured / expected, 1.0, 0.2)
                << "FLE " << fle << " target " << k << ": measured RMS TRE " << measured << ", predicted " << expected;
        }
        // Fitzpatrick: E[FRE^2] = (1 - 2/N) FLE^2.
        const double fre = std::sqrt(fre2 / trials);
        EXPECT_NEAR(fre / (fle * std::sqrt(1.0 - 2.0 / n)), 1.0, 0.1) << "FLE " << fle << ": RMS FRE " << fre;
    }
}

TEST(TreSimulation, HeadMotionBetweenTouchesLeavesTheResultUnchanged) {
    std::mt19937 rng(99);
    const auto image = test::uTubeFiducials();
    const Eigen::Isometry3d ref_to_image = test::randomRigid(rng, 50);
    const double tracker_noise = 0.1;  // RMS, per touch, tracker frame
    double worst_static = 0, worst_moving = 0, naive_error = 0;
    for (int trial = 0; trial < 30; ++trial) {
        // The same tip noise for both sessions; only the head pose differs between them.
        std::vector<Eigen::Vector3d> noise;
        for (std::size_t i = 0; i < image.size(); ++i) noise.push_back(test::noise3(rng, tracker_noise));
        const Eigen::Isometry3d still = test::randomRigid(rng, 300) * Eigen::Translation3d(0, 0, 900);
        std::vector<Eigen::Vector3d> static_ref, moving_ref, naive_world;
        for (std::size_t i = 0; i < image.size(); ++i) {
            const Eigen::Vector3d fid_ref = ref_to_image.inverse() * image[i];
            // Head still: the reference pose is the same for every touch.
            const RigidTransform pose_still("reference", "tracker", still);
            static_ref.push_back(toReference(pose_still, pose_still.applyToPoint(fid_ref) + noise[i]));
            // Head moving: a new reference pose for every touch (up to ~20 deg and 40 mm).
            Eigen::Isometry3d moved = still;
            moved.rotate(Eigen::AngleAxisd(0.35 * std::sin(1.3 * static_cast<double>(i) + trial), Eigen::Vector3d(0.3, 1, 0.2).normalized()));
            moved.pretranslate(Eigen::Vector3d(15.0 * static_cast<double>(i), -8.0 * static_cast<double>(i), 5.0));
            const RigidTransform pose_moved("reference", "tracker", moved);
            // The same tip error as in the still session, seen from the reference template.
            const Eigen::Vector3d tip_world = pose_moved.applyToPoint(fid_ref) + pose_moved.rotation() * still.linear().transpose() * noise[i];
            moving_ref.push_back(toReference(pose_moved, tip_world));
            naive_world.push_back(tip_world);
        }
        const auto a = registerPoints(image, static_ref, kTargets, {});
        const auto b = registerPoints(image, moving_ref, kTargets, {});
        for (const auto& target : kTargets) {
            const Eigen::Vector3d t_ref = ref_to_image.inverse() * target;
            worst_static = std::max(worst_static, (a.moving_to_fixed.applyToPoint(t_ref) - target).norm());
            // Same noise in the reference frame: the two sessions agree to rounding.
            worst_moving = std::max(worst_moving, (b.moving_to_fixed.applyToPoint(t_ref) - a.moving_to_fixed.applyToPoint(t_ref)).norm());
        }
        EXPECT_NEAR(a.fre_rms_mm, b.fre_rms_mm, 1e-9);
        // Registering the raw tracker-frame touches instead: the head motion ruins the fit, and the
        // registration refuses it.
        naive_error = std::max(naive_error, registerPoints(image, naive_world, {}, plainFit(0.25)).fre_rms_mm);
        try {
            const auto naive = registerPoints(image, naive_world, {}, {});
            ADD_FAILURE() << "registered " << naive.used.size() << " fiducials, FRE " << naive.fre_rms_mm << " "
                          << ::testing::PrintToString(naive.warnings);
        } catch (const RegistrationRefused&) {
        }
    }
    EXPECT_LT(worst_static, 0.5);  // within noise (tracker noise 0.1 mm RMS)
    EXPECT_LT(worst_moving, 1e-9);
    EXPECT_GT(naive_error, 5.0);
}

TEST(TreSimulation, HeadMotionWithIndependentNoiseStaysWithinThePrediction) {
    std::mt19937 rng(5);
    const auto image = test::uTubeFiducials();
    const double fle = 0.2;  // tracker-side only here
    double sum2_moving = 0;
    const int trials = 600;
    for (int t = 0; t < trials; ++t) {
        const Eigen::Isometry3d ref_to_image = test::randomRigid(rng, 50);
        std::vector<Eigen::Vector3d> ref;
        for (std::size_t i = 0; i < image.size(); ++i) {
            const Eigen::Isometry3d pose = test::randomRigid(rng, 300) * Eigen::Translation3d(0, 0, 900);
            const RigidTransform p("reference", "tracker", pose);
            ref.push_back(toReference(p, p.applyToPoint(ref_to_image.inverse() * image[i]) + test::noise3(rng, fle)));
        }
        const auto r = registerPoints(image, ref, kTargets, plainFit(fle));
        sum2_moving += (r.moving_to_fixed.applyToPoint(ref_to_image.inverse() * kTargets[0]) - kTargets[0]).squaredNorm();
    }
    const double predicted = predictTre(image, kTargets[0], fle);
    EXPECT_NEAR(std::sqrt(sum2_moving / trials) / predicted, 1.0, 0.2);
}
