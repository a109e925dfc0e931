// Paired-point registration: exact recovery, FRE, refusals, outlier flagging, Fitzpatrick's TRE on an
// analytic layout, and the tracker side (tip relative to the reference template).
#include <gtest/gtest.h>

#include "refused.hpp"
#include "simulated.hpp"
#include "trident/registration/paired.hpp"

using namespace trident;
using namespace trident::registration;
using trident::test::refusalOf;

namespace {

std::vector<Eigen::Vector3d> mapAll(const Eigen::Isometry3d& t, const std::vector<Eigen::Vector3d>& p) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& x : p) out.push_back(t * x);
    return out;
}

}  // namespace

TEST(PairedRegistration, RecoversAnExactTransformWithZeroFre) {
    std::mt19937 rng(7);
    const auto image = test::uTubeFiducials();
    for (int trial = 0; trial < 20; ++trial) {
        const Eigen::Isometry3d ref_to_image = test::randomRigid(rng);
        const auto reference = mapAll(ref_to_image.inverse(), image);
        const auto r = registerPoints(image, reference, {Eigen::Vector3d(0, 20, -15)}, {});
        EXPECT_EQ(r.moving_to_fixed.from(), "reference");
        EXPECT_EQ(r.moving_to_fixed.to(), "image");
        EXPECT_LT((r.moving_to_fixed.matrix().matrix() - ref_to_image.matrix()).cwiseAbs().maxCoeff(), 1e-9);
        EXPECT_NEAR(r.moving_to_fixed.rotation().determinant(), 1.0, 1e-12);
        ASSERT_EQ(r.fre_mm.size(), image.size());
        for (double e : r.fre_mm) EXPECT_LT(e, 1e-9);
        EXPECT_LT(r.fre_rms_mm, 1e-9);
        EXPECT_TRUE(r.outliers.empty());
        EXPECT_EQ(r.used, (std::vector<int>{0, 1, 2, 3, 4, 5}));
        ASSERT_EQ(r.predicted_tre_mm.size(), 1u);
        EXPECT_GT(r.predicted_tre_mm[0], 0.0);
        EXPECT_EQ(r.correspondence, (std::vector<int>{0, 1, 2, 3, 4, 5}));
    }
}

TEST(PairedRegistration, FreIsTheResidualOfEachFiducial) {
    // A known perturbation of one point of an otherwise exact set: the per-point FRE and the RMS
    // are the residuals of the least-squares fit, which sum (as vectors) to zero.
    const auto image = test::uTubeFiducials();
    auto moving = image;
    moving[2] += Eigen::Vector3d(0, 0, 1.0);
    PairedOptions keep_all;  // the plain least-squares fit: no exclusion
    keep_all.ordered = true;
    keep_all.outlier_factor = 1e6;
    const auto r = registerPoints(image, moving, {}, keep_all);
    double s2 = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < image.size(); ++i) {
        const Eigen::Vector3d res = r.moving_to_fixed.applyToPoint(moving[i]) - image[i];
        EXPECT_NEAR(r.fre_mm[i], res.norm(), 1e-12);
        s2 += res.squaredNorm();
        sum += res;
    }
    EXPECT_NEAR(r.fre_rms_mm, std::sqrt(s2 / 6.0), 1e-12);
    EXPECT_LT(sum.norm(), 1e-9);
    EXPECT_GT(r.fre_mm[2], 0.5);  // the perturbed point carries most of the error
}

TEST(PairedRegistration, RefusesDegenerateInputWithTheReason) {
    const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {10, 0, 0}};
    auto e = refusalOf([&] { registerPoints(two, two, {}, {}); });
    EXPECT_EQ(e.reason(), RefusalReason::TOO_FEW_POINTS);
    EXPECT_NE(std::string(e.what()).find("need at least 3 fiducials, got 2"), std::string::npos) << e.what();

    const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {10, 0, 0}, {20, 0.01, 0}};
    e = refusalOf([&] { registerPoints(line, line, {}, {}); });
    EXPECT_EQ(e.reason(), RefusalReason::COLLINEAR);
    EXPECT_NE(std::string(e.what()).find("3 fiducials (image) are collinear"), std::string::npos) << e.what();

    const auto u = test::uTubeFiducials();
    auto fewer = u;
    fewer.pop_back();
    PairedOptions ordered;
    ordered.ordered = true;
    e = refusalOf([&] { registerPoints(u, fewer, {}, ordered); });
    EXPECT_EQ(e.reason(), RefusalReason::COUNT_MISMATCH);
    EXPECT_NE(std::string(e.what()).find("6 fiducials (image) and 5 tracker points"), std::string::npos) << e.what();

    auto nan = u;
    nan[3].y() = std::nan("");
    e = refusalOf([&] { registerPoints(u, nan, {}, {}); });
    EXPECT_EQ(e.reason(), RefusalReason::NON_FINITE_INPUT);
    EXPECT_NE(std::string(e.what()).find("tracker point 4"), std::string::npos) << e.what();
    e = refusalOf([&] { registerPoints(nan, u, {}, {}); });
    EXPECT_NE(std::string(e.what()).find("image fiducial 4"), std::string::npos) << e.what();

    auto duplicate = u;
    duplicate[4] = duplicate[1] + Eigen::Vector3d(0.2, 0, 0);
    e = refusalOf([&] { registerPoints(duplicate, u, {}, {}); });
    EXPECT_EQ(e.reason(), RefusalReason::INVALID_INPUT);
    EXPECT_NE(std::string(e.what()).find("image fiducials 2 and 5 are 0.2 mm apart"), std::string::npos) << e.what();

    PairedOptions zero;
    zero.fle_mm = 0;
    e = refusalOf([&] { registerPoints(u, u, {}, zero); });
    EXPECT_EQ(e.reason(), RefusalReason::INVALID_INPUT);

    e = refusalOf([&] { predictTre(line, Eigen::Vector3d::Zero(), 0.25); });
    EXPECT_EQ(e.reason(), RefusalReason::COLLINEAR);
    // The refusal is a ConfigError, so the shell exits with 2.
    EXPECT_THROW(registerPoints(two, two, {}, {}), ConfigError);
}

TEST(PairedRegistration, FlagsAndNamesAnOutlierFiducial) {
    std::mt19937 rng(11);
    const auto image = test::uTubeFiducials();
    const double fle = 0.2;
    int flagged_right = 0;
    for (int trial = 0; trial < 50; ++trial) {
        const Eigen::Isometry3d t = test::randomRigid(rng);
        auto moving = mapAll(t.inverse(), image);
        for (auto& p : moving) p += test::noise3(rng, fle);
        const int bad = trial % 6;
        moving[static_cast<std::size_t>(bad)] += t.inverse().linear() * Eigen::Vector3d(2.0, -1.5, 1.0);  // 2.7 mm
        PairedOptions o;
        o.fle_mm = fle;
        for (bool ordered : {false, true}) {
            o.ordered = ordered;
            const auto r = registerPoints(image, moving, {}, o);
            if (r.outliers.size() == 1 && r.outliers[0].fixed_index == bad) ++flagged_right;
            for (const auto& x : r.outliers) {
                EXPECT_NE(x.reason.find("fiducial " + std::to_string(x.fixed_index + 1)), std::string::npos) << x.reason;
                EXPECT_TRUE(std::isnan(r.fre_mm[static_cast<std::size_t>(x.fixed_index)]));
            }
            EXPECT_EQ(r.used.size() + r.outliers.size(), image.size());
        }
    }
    EXPECT_GE(flagged_right, 2 * 48);
}

TEST(PairedRegistration, RarelyFlagsAnOutlierInPureNoise) {
    std::mt19937 rng(12);
    const auto image = test::uTubeFiducials();
    int flagged = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const Eigen::Isometry3d t = test::randomRigid(rng);
        auto moving = mapAll(t.inverse(), image);
        for (auto& p : moving) p += test::noise3(rng, 0.3);
        PairedOptions o;
        o.fle_mm = 0.3;
        if (!registerPoints(image, moving, {}, o).outliers.empty()) ++flagged;
    }
    // A 3-sigma limit on a 3D residual: a few per cent of noise-only trials at most.
    EXPECT_LT(flagged, 20) << flagged << " of 400 noise-only trials flagged an outlier";
}

TEST(PairedRegistration, TreMatchesFitzpatrickOnAnAnalyticLayout) {
    // Four fiducials (+-a, 0, 0), (0, +-a, 0): f_x^2 = f_y^2 = a^2/2, f_z^2 = a^2; at (0, 0, h)
    // TRE^2 = FLE^2 / 4 * (1 + 4 h^2 / (3 a^2)).
    const double a = 20, fle = 0.3;
    const std::vector<Eigen::Vector3d> f = {{a, 0, 0}, {-a, 0, 0}, {0, a, 0}, {0, -a, 0}};
    for (double h : {0.0, 10.0, 35.0}) {
        EXPECT_NEAR(predictTre(f, Eigen::Vector3d(0, 0, h), fle), fle / 2 * std::sqrt(1 + 4 * h * h / (3 * a * a)), 1e-12);
    }
    // At the centroid: FLE / sqrt(N), for any layout.
    const auto u = test::uTubeFiducials();
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : u) c += p / 6.0;
    EXPECT_NEAR(predictTre(u, c, 0.5), 0.5 / std::sqrt(6.0), 1e-12);
    // In the plane at (x, 0, 0): d_y = x, d_z = x, d_x = 0 -> 1 + (x^2/(a^2/2) + x^2/a^2)/3.
    EXPECT_NEAR(predictTre(f, Eigen::Vector3d(15, 0, 0), fle),
                fle / 2 * std::sqrt(1 + (15.0 * 15 / (a * a / 2) + 15.0 * 15 / (a * a)) / 3), 1e-12);
}

TEST(TrackerSide, ToReferenceUndoesTheReferencePose) {
    std::mt19937 rng(3);
    const Eigen::Isometry3d pose = test::randomRigid(rng, 800);
    const RigidTransform ref_to_world("reference", "tracker", pose);
    const Eigen::Vector3d p_ref(12, -4, 30);
    EXPECT_LT((toReference(ref_to_world, pose * p_ref) - p_ref).norm(), 1e-9);
}
