// Paired-point registration that never accepts a bad fit: order-free pairing of unequal sets, outliers
// excluded (the final transform is the least-squares fit of the fiducials kept), the site's FRE limits,
// a wrong --ordered order, and verification landmarks. Truth: simulated transforms and touches.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <numbers>
#include <numeric>

#include "refused.hpp"
#include "simulated.hpp"
#include "trident/registration/paired.hpp"

using namespace trident;
using namespace trident::registration;
using trident::test::refusalOf;

namespace {

// The least-squares fit of the given pairs, computed here from Eigen alone.
Eigen::Isometry3d leastSquares(const std::vector<Eigen::Vector3d>& fixed, const std::vector<Eigen::Vector3d>& moving) {
    Eigen::Matrix3Xd f(3, static_cast<Eigen::Index>(fixed.size())), m(3, static_cast<Eigen::Index>(fixed.size()));
    for (std::size_t i = 0; i < fixed.size(); ++i) {
        f.col(static_cast<Eigen::Index>(i)) = fixed[i];
        m.col(static_cast<Eigen::Index>(i)) = moving[i];
    }
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.matrix() = Eigen::umeyama(m, f, false);
    return t;
}

// How far two moving -> fixed transforms place the point that `b` maps to `at` (fixed frame).
double translationDiffMm(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const Eigen::Vector3d& at) {
    return (a * (b.inverse() * at) - at).norm();
}

double rotationDiffDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
    return Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle() * 180.0 / std::numbers::pi;
}

// Shuffled, noisy tracker touches of `image` (moving[perm[i]] is image[i]).
struct Touches {
    Eigen::Isometry3d ref_to_image;
    std::vector<int> perm;
    std::vector<Eigen::Vector3d> moving;
};
Touches shuffledTouches(const std::vector<Eigen::Vector3d>& image, std::mt19937& rng, double noise_mm) {
    Touches t;
    t.ref_to_image = test::randomRigid(rng);
    t.perm.resize(image.size());
    std::iota(t.perm.begin(), t.perm.end(), 0);
    std::shuffle(t.perm.begin(), t.perm.end(), rng);
    t.moving.resize(image.size());
    for (std::size_t i = 0; i < image.size(); ++i) {
        t.moving[static_cast<std::size_t>(t.perm[i])] = t.ref_to_image.inverse() * image[i] + test::noise3(rng, noise_mm);
    }
    return t;
}

}  // namespace

// The case: shuffled fiducials, one touched a few mm off. The outlier is named and left out,
// and the registration is exactly the least-squares fit of the others (to rounding), with the TRE of
// the fiducials used.
TEST(RegistrationSafety, ShuffledWithAnOutlierGivesTheFitOfTheKeptFiducials) {
    std::mt19937 rng(101);
    const auto image = test::eightFiducials();
    const Eigen::Vector3d site(0, 20, -15);
    for (int trial = 0; trial < 30; ++trial) {
        auto t = shuffledTouches(image, rng, 0.1);
        const int bad = trial % static_cast<int>(image.size());
        const double off = 2.0 + 0.1 * trial;  // 2 .. 4.9 mm: beyond the 1.5 mm gate
        t.moving[static_cast<std::size_t>(t.perm[static_cast<std::size_t>(bad)])] +=
            off * Eigen::Vector3d(0.6, -0.64, 0.48);
        const auto r = registerPoints(image, t.moving, {site}, {});
        ASSERT_EQ(r.outliers.size(), 1u) << trial;
        EXPECT_EQ(r.outliers[0].fixed_index, bad);
        EXPECT_EQ(r.outliers[0].moving_index, t.perm[static_cast<std::size_t>(bad)]);
        EXPECT_NEAR(r.outliers[0].error_mm, off, 0.4);  // off, plus the noise of the fit
        EXPECT_NE(r.outliers[0].reason.find("fiducial " + std::to_string(bad + 1)), std::string::npos);
        std::vector<Eigen::Vector3d> kept_f, kept_m;
        for (std::size_t i = 0; i < image.size(); ++i) {
            if (static_cast<int>(i) == bad) continue;
            kept_f.push_back(image[i]);
            kept_m.push_back(t.moving[static_cast<std::size_t>(t.perm[i])]);
            EXPECT_EQ(r.correspondence[i], t.perm[i]);
        }
        EXPECT_EQ(r.correspondence[static_cast<std::size_t>(bad)], -1);
        const Eigen::Isometry3d ls = leastSquares(kept_f, kept_m);
        EXPECT_LT(translationDiffMm(r.moving_to_fixed.matrix(), ls, site), 0.01);
        EXPECT_LT(rotationDiffDeg(r.moving_to_fixed.matrix(), ls), 0.01);
        ASSERT_TRUE(r.before_exclusion);
        EXPECT_EQ(r.before_exclusion->fiducials, 8);
        EXPECT_GT(r.before_exclusion->fre_rms_mm, r.fre_rms_mm);
        EXPECT_GT(r.before_exclusion->translation_change_mm, 0.0);
        ASSERT_EQ(r.predicted_tre_mm.size(), 1u);
        EXPECT_NEAR(r.predicted_tre_mm[0], predictTre(kept_f, site, PairedOptions{}.fle_mm), 1e-12);
    }
}

// An outlier within the pairing gate is caught by the leave-one-out test, excluded, and the fit redone.
TEST(RegistrationSafety, ASubtleOutlierIsExcludedByTheLeaveOneOutTest) {
    std::mt19937 rng(102);
    const auto image = test::uTubeFiducials();
    int right = 0;
    for (int trial = 0; trial < 40; ++trial) {
        auto t = shuffledTouches(image, rng, 0.05);
        const int bad = trial % 6;
        t.moving[static_cast<std::size_t>(t.perm[static_cast<std::size_t>(bad)])] += Eigen::Vector3d(0.56, 0.4, -0.4);  // 0.8 mm
        PairedOptions o;
        o.fle_mm = 0.1;  // gate 1 mm, expected error of a fiducial about 0.1 mm
        const auto r = registerPoints(image, t.moving, {}, o);
        if (r.outliers.size() != 1 || r.outliers[0].fixed_index != bad) {
            ADD_FAILURE() << "trial " << trial << ": " << ::testing::PrintToString(r.warnings);
            continue;
        }
        ++right;
        EXPECT_GT(r.outliers[0].ratio, o.outlier_factor);
        std::vector<Eigen::Vector3d> kept_f, kept_m;
        for (std::size_t i = 0; i < image.size(); ++i) {
            if (static_cast<int>(i) == bad) continue;
            kept_f.push_back(image[i]);
            kept_m.push_back(t.moving[static_cast<std::size_t>(t.perm[i])]);
        }
        const Eigen::Isometry3d ls = leastSquares(kept_f, kept_m);
        EXPECT_LT(translationDiffMm(r.moving_to_fixed.matrix(), ls, Eigen::Vector3d(0, 20, -15)), 0.01);
        EXPECT_LT(rotationDiffDeg(r.moving_to_fixed.matrix(), ls), 0.01);
    }
    // 0.8 mm, inside the 1 mm gate, against 0.05 mm noise: about twice the limit of 3 expected errors;
    // every trial is caught.
    EXPECT_EQ(right, 40);
}

// More tracker points than fiducials (rests, a repeated touch) and fewer (a fiducial not touched).
TEST(RegistrationSafety, UnequalSetsNameTheExtrasAndTheMissing) {
    std::mt19937 rng(103);
    const auto image = test::uTubeFiducials();
    auto t = shuffledTouches(image, rng, 0.1);
    auto moving = t.moving;
    moving.push_back(t.ref_to_image.inverse() * Eigen::Vector3d(0, 80, 60));   // rest before
    moving.push_back(t.ref_to_image.inverse() * Eigen::Vector3d(-50, 90, 70)); // rest after
    moving.push_back(t.moving[static_cast<std::size_t>(t.perm[2])] + test::noise3(rng, 0.05));  // fiducial 3 again
    const auto r = registerPoints(image, moving, {}, {});
    EXPECT_EQ(r.used.size(), 6u);
    EXPECT_TRUE(r.outliers.empty());
    EXPECT_TRUE(r.missing.empty());
    ASSERT_EQ(r.extra_moving.size(), 3u);
    EXPECT_NE(std::find(r.extra_moving.begin(), r.extra_moving.end(), 6), r.extra_moving.end());
    EXPECT_NE(std::find(r.extra_moving.begin(), r.extra_moving.end(), 7), r.extra_moving.end());
    for (std::size_t i = 0; i < image.size(); ++i) {
        if (i == 2) {
            EXPECT_TRUE(r.correspondence[i] == t.perm[i] || r.correspondence[i] == 8);
        } else {
            EXPECT_EQ(r.correspondence[i], t.perm[i]);
        }
    }
    EXPECT_LT(translationDiffMm(r.moving_to_fixed.matrix(), t.ref_to_image, Eigen::Vector3d(0, 20, -15)), 0.5);

    // Two fiducials never touched: registered from the four others, the two named.
    std::vector<Eigen::Vector3d> four;
    for (std::size_t i = 0; i < image.size(); ++i) {
        if (i != 1 && i != 4) four.push_back(t.moving[static_cast<std::size_t>(t.perm[i])]);
    }
    const auto q = registerPoints(image, four, {}, {});
    EXPECT_EQ(q.missing, (std::vector<int>{1, 4}));
    EXPECT_EQ(q.used, (std::vector<int>{0, 2, 3, 5}));
    EXPECT_TRUE(std::isnan(q.fre_mm[1]) && std::isnan(q.fre_mm[4]));
    EXPECT_NE(::testing::PrintToString(q.warnings).find("fiducials 2 and 5 matched no tracker point"), std::string::npos)
        << ::testing::PrintToString(q.warnings);

    // Below the site's minimum: refused.
    PairedOptions five;
    five.min_fiducials = 5;
    const auto e = refusalOf([&] { registerPoints(image, four, {}, five); });
    EXPECT_EQ(e.reason(), RefusalReason::TOO_FEW_POINTS);
}

// An outlier whose exclusion would leave too few fiducials: refused, naming the one to re-touch.
TEST(RegistrationSafety, RefusesWhenTooFewWouldRemain) {
    std::mt19937 rng(104);
    const std::vector<Eigen::Vector3d> image = {{-25, 0, 0}, {-6, 30, 0}, {21, 17, -2}, {26, -3, 3}};
    auto t = shuffledTouches(image, rng, 0.02);
    t.moving[static_cast<std::size_t>(t.perm[1])] += Eigen::Vector3d(0.5, 0.5, 0.5);  // 0.87 mm, within the gate
    PairedOptions o;
    o.fle_mm = 0.05;
    o.min_fiducials = 4;
    try {
        registerPoints(image, t.moving, {}, o);
        FAIL() << "expected a refusal";
    } catch (const FitRefused& e) {
        EXPECT_EQ(e.reason(), RefusalReason::OUTLIER);
        EXPECT_EQ(e.retouch(), (std::vector<int>{1}));
        EXPECT_NE(std::string(e.what()).find("re-touch fiducial 2"), std::string::npos) << e.what();
    }
}

// The site's limits: a fit beyond registration.max_fre_mm or registration.max_fiducial_error_mm is
// refused, with the figures, and carries the fit and the fiducials to re-touch.
TEST(RegistrationSafety, AFitBeyondTheSiteLimitsIsRefused) {
    std::mt19937 rng(105);
    const auto image = test::uTubeFiducials();
    auto t = shuffledTouches(image, rng, 0.6);
    PairedOptions o;
    o.fle_mm = 0.6;  // noisy touches, honestly declared: no outlier, but a large FRE
    o.max_fre_mm = 0.2;
    try {
        registerPoints(image, t.moving, {}, o);
        FAIL() << "expected a refusal";
    } catch (const FitRefused& e) {
        EXPECT_EQ(e.reason(), RefusalReason::POOR_FIT);
        EXPECT_GT(e.fit().fre_rms_mm, 0.2);
        EXPECT_EQ(e.fit().used.size(), 6u);
        EXPECT_NE(std::string(e.what()).find("registration.max_fre_mm 0.2"), std::string::npos) << e.what();
        ASSERT_EQ(e.retouch().size(), 1u);  // the worst fiducial
        const auto worst = std::max_element(e.fit().fre_mm.begin(), e.fit().fre_mm.end()) - e.fit().fre_mm.begin();
        EXPECT_EQ(e.retouch()[0], worst);
    }

    // One fiducial off by 1.2 mm with a declared FLE of 0.5 mm: no outlier (its leave-one-out error is
    // about 2 expected errors), but its FRE, about 0.9 mm, is over a 0.7 mm limit.
    auto u = shuffledTouches(image, rng, 0.05);
    u.moving[static_cast<std::size_t>(u.perm[3])] += Eigen::Vector3d(1.2, 0, 0);
    PairedOptions p;
    p.fle_mm = 0.5;
    p.max_fiducial_error_mm = 0.7;
    try {
        registerPoints(image, u.moving, {}, p);
        FAIL() << "expected a refusal";
    } catch (const FitRefused& e) {
        EXPECT_EQ(e.reason(), RefusalReason::POOR_FIT);
        EXPECT_EQ(e.retouch(), (std::vector<int>{3}));
        EXPECT_NE(std::string(e.what()).find("fiducial 4 with FRE"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("registration.max_fiducial_error_mm 0.7"), std::string::npos) << e.what();
    }
    p.max_fiducial_error_mm = 1.5;
    EXPECT_NO_THROW(registerPoints(image, u.moving, {}, p));
}

// The first case: points in an order that does not match the image. Order-free (the default),
// the order is found; --ordered refuses and says that another order fits.
TEST(RegistrationSafety, AWrongOrderIsFoundOrRefusedNeverRegistered) {
    std::mt19937 rng(106);
    const auto image = test::uTubeFiducials();
    auto t = shuffledTouches(image, rng, 0.1);
    const auto r = registerPoints(image, t.moving, {}, {});
    EXPECT_EQ(r.correspondence, t.perm);
    EXPECT_LT(translationDiffMm(r.moving_to_fixed.matrix(), t.ref_to_image, Eigen::Vector3d(0, 20, -15)), 0.5);

    PairedOptions ordered;
    ordered.ordered = true;
    const auto e = refusalOf([&] { registerPoints(image, t.moving, {}, ordered); });
    EXPECT_EQ(e.reason(), RefusalReason::WRONG_ORDER);
    EXPECT_NE(std::string(e.what()).find("do not fit in the given order"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("drop --ordered"), std::string::npos) << e.what();

    // Two fiducials swapped: still refused in ordered mode, not "registered" from the other four.
    std::vector<Eigen::Vector3d> swapped;
    for (std::size_t i = 0; i < image.size(); ++i) swapped.push_back(t.moving[static_cast<std::size_t>(t.perm[i])]);
    std::swap(swapped[1], swapped[4]);
    EXPECT_EQ(refusalOf([&] { registerPoints(image, swapped, {}, ordered); }).reason(), RefusalReason::WRONG_ORDER);
    std::swap(swapped[1], swapped[4]);
    EXPECT_NO_THROW(registerPoints(image, swapped, {}, ordered));
}

TEST(RegistrationSafety, AVerificationLandmarkBeyondTheLimitRaisesTheAlarm) {
    std::mt19937 rng(107);
    const Eigen::Isometry3d t = test::randomRigid(rng);
    const RigidTransform reg("reference", "image", t);
    const Eigen::Vector3d cusp(4, 22, -9);
    const auto ok = checkLandmark(reg, cusp, t.inverse() * (cusp + Eigen::Vector3d(0.3, 0, 0)), 1.0);
    EXPECT_NEAR(ok.distance_mm, 0.3, 1e-9);
    EXPECT_FALSE(ok.alarm);
    const auto bad = checkLandmark(reg, cusp, t.inverse() * (cusp + Eigen::Vector3d(0, 1.2, 0.5)), 1.0);
    EXPECT_NEAR(bad.distance_mm, 1.3, 1e-9);
    EXPECT_TRUE(bad.alarm);
    EXPECT_EQ(refusalOf([&] { checkLandmark(reg, Eigen::Vector3d(NAN, 0, 0), cusp, 1.0); }).reason(),
              RefusalReason::NON_FINITE_INPUT);
    EXPECT_EQ(refusalOf([&] { checkLandmark(reg, cusp, cusp, 0.0); }).reason(), RefusalReason::INVALID_INPUT);
    EXPECT_THROW(checkLandmark(reg, cusp, cusp, 1.0, "tracker"), FrameMismatchError);
}
