#include <gtest/gtest.h>

#include "refusal_of.hpp"
#include "../text_assertions.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "trident/instrument_calibration/pivot.hpp"
#include "trident/instrument_calibration/pivot_simulator.hpp"
#include "trident/instrument_calibration/refusal.hpp"
#include "trident/instrument_calibration/result_json.hpp"

namespace ic = trident::instrument_calibration;

namespace {

constexpr double kRad = std::numbers::pi / 180.0;

ic::PivotOptions with(ic::PivotMethod m) {
    ic::PivotOptions o;
    o.method = m;
    return o;
}

ic::PivotSimulation noiseless() {
    ic::PivotSimulation s;
    s.noise_position_mm = 0.0;
    s.noise_rotation_deg = 0.0;
    return s;
}

double tipError(const ic::PivotResult& r, const ic::PivotSimulation& s) { return (r.tip_offset_mm - s.tip_mm).norm(); }

using trident::test::refusalOf;

using trident::test::contains;

std::string fixed2(double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.2f", v);
    return b;
}

ic::PivotOptions sphereMean() {
    ic::PivotOptions o = with(ic::PivotMethod::SPHERE);
    o.sphere_reference = ic::SphereReference::MEAN;
    return o;
}

// The methods compared against the truth, with a name for the report.
struct Variant {
    std::string name;
    ic::PivotOptions options;
};
std::vector<Variant> variants() {
    return {{"algebraic", with(ic::PivotMethod::ALGEBRAIC)},
            {"robust", with(ic::PivotMethod::ROBUST)},
            {"sphere_mean", sphereMean()},
            {"sphere_first_sample", with(ic::PivotMethod::SPHERE)}};
}

// Mean tip error over `seeds` simulations (the same seeds for every setting).
double meanTipError(ic::PivotSimulation s, ic::PivotOptions o, int seeds) {
    double sum = 0.0;
    o.min_rotation_spread_deg = 5.0;
    for (int k = 0; k < seeds; ++k) {
        s.seed = 1000 + static_cast<std::uint64_t>(k);
        const auto sim = ic::simulatePivot(s);
        sum += tipError(ic::calibratePivot(sim.poses, o), s);
    }
    return sum / seeds;
}

}  // namespace

// --- simulator -------------------------------------------------------------------------------

TEST(PivotSimulator, TruthPivotsAboutThePitAndIsSeeded) {
    ic::PivotSimulation s;
    s.outlier_fraction = 0.05;
    const auto a = ic::simulatePivot(s);
    ASSERT_EQ(a.poses.size(), 200u);
    ASSERT_EQ(a.marker_frames.size(), 200u);
    std::size_t outliers = 0;
    double max_tilt = 0.0;
    for (std::size_t i = 0; i < a.truth.size(); ++i) {
        EXPECT_LT((a.truth[i] * s.tip_mm - s.pivot_mm).norm(), 1e-9);
        const Eigen::Vector3d shaft = (a.truth[i].translation() - s.pivot_mm).normalized();
        max_tilt = std::max(max_tilt, std::acos(std::clamp(shaft.dot(s.up.normalized()), -1.0, 1.0)) / kRad);
        outliers += a.outlier[i] ? 1 : 0;
        if (!a.outlier[i]) {
            EXPECT_LT((a.poses[i] * s.tip_mm - s.pivot_mm).norm(), 0.3);
        } else {
            EXPECT_GT((a.poses[i].translation() - a.truth[i].translation()).norm(), 1.9);
        }
    }
    EXPECT_EQ(outliers, 10u);
    EXPECT_LE(max_tilt, 30.0 + 1e-9);
    EXPECT_GT(max_tilt, 25.0);
    const auto b = ic::simulatePivot(s);
    for (std::size_t i = 0; i < a.poses.size(); ++i) EXPECT_EQ(a.poses[i].matrix(), b.poses[i].matrix());
    s.seed = 2;
    EXPECT_NE(ic::simulatePivot(s).poses[0].matrix(), a.poses[0].matrix());
}

// --- rotation spread -------------------------------------------------------------------------

TEST(RotationSpread, MaxAngleFromTheMeanAndPrincipalAxes) {
    std::vector<Eigen::Matrix3d> r;
    const Eigen::Matrix3d base = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    for (double a : {-20.0, 20.0}) r.push_back(base * Eigen::AngleAxisd(a * kRad, Eigen::Vector3d::UnitX()).toRotationMatrix());
    const auto s = ic::measureRotationSpread(r);
    EXPECT_NEAR(s.max_deg, 20.0, 1e-9);
    EXPECT_NEAR(s.principal_deg(0), 20.0, 1e-9);
    EXPECT_NEAR(s.principal_deg(1), 0.0, 1e-6);
    EXPECT_NEAR(std::abs(s.principal_axes.col(0).dot(Eigen::Vector3d::UnitX())), 1.0, 1e-9);
    EXPECT_TRUE(s.mean_rotation.isApprox(base, 1e-12));
    EXPECT_EQ(ic::measureRotationSpread({}).max_deg, 0.0);
}

// --- exactness on noiseless data -------------------------------------------------------------

TEST(Pivot, NoiselessAlgebraicAndSphereAreExactAndAgree) {
    const auto s = noiseless();
    const auto sim = ic::simulatePivot(s);
    const auto alg = ic::calibratePivot(sim.poses, with(ic::PivotMethod::ALGEBRAIC));
    const auto sph = ic::calibratePivot(sim.poses, with(ic::PivotMethod::SPHERE));
    const auto sph_mean = ic::calibratePivot(sim.poses, sphereMean());
    const auto rob = ic::calibratePivot(sim.poses, with(ic::PivotMethod::ROBUST));
    EXPECT_LT((sph_mean.tip_offset_mm - alg.tip_offset_mm).norm(), 1e-9);
    EXPECT_LT((sph_mean.pivot_point_mm - alg.pivot_point_mm).norm(), 1e-9);
    EXPECT_LT(tipError(alg, s), 1e-9);
    EXPECT_LT((alg.pivot_point_mm - s.pivot_mm).norm(), 1e-9);
    EXPECT_LT((sph.tip_offset_mm - alg.tip_offset_mm).norm(), 1e-9);
    EXPECT_LT((sph.pivot_point_mm - alg.pivot_point_mm).norm(), 1e-9);
    EXPECT_LT((rob.tip_offset_mm - alg.tip_offset_mm).norm(), 1e-9);
    EXPECT_EQ(rob.samples_rejected, 0u);
    EXPECT_LT(alg.rms_mm, 1e-9);
    EXPECT_LT(sph.rms_mm, 1e-9);
    EXPECT_EQ(alg.samples_used, 200u);
    EXPECT_EQ(alg.method, ic::PivotMethod::ALGEBRAIC);
    EXPECT_EQ(sph.method, ic::PivotMethod::SPHERE);
    EXPECT_TRUE(alg.warnings.empty());
}

TEST(Pivot, NoiselessMarkerInputSphereEqualsAlgebraic) {
    const auto s = noiseless();
    const auto sim = ic::simulatePivot(s);
    // Tool model given: the tool frame is the simulated one, so the tip is the truth.
    const auto sph = ic::calibratePivotFromMarkers(sim.marker_frames, with(ic::PivotMethod::SPHERE), s.markers);
    const auto alg = ic::calibratePivotFromMarkers(sim.marker_frames, with(ic::PivotMethod::ALGEBRAIC), s.markers);
    EXPECT_LT(tipError(sph, s), 1e-9);
    EXPECT_LT((sph.pivot_point_mm - s.pivot_mm).norm(), 1e-9);
    EXPECT_LT((sph.tip_offset_mm - alg.tip_offset_mm).norm(), 1e-9);
    EXPECT_LT((sph.pivot_point_mm - alg.pivot_point_mm).norm(), 1e-9);
    // Eqs. 10-12 alone, with either reference equation.
    EXPECT_LT((ic::sphereCentre(sim.marker_frames) - s.pivot_mm).norm(), 1e-9);
    EXPECT_LT((ic::sphereCentre(sim.marker_frames, 1e-6, ic::SphereReference::MEAN) - s.pivot_mm).norm(), 1e-9);
    EXPECT_LT(tipError(ic::calibratePivotFromMarkers(sim.marker_frames, sphereMean(), s.markers), s), 1e-9);

    // No model: the tool frame is the world frame at the first sample (paper, eq. 13), where the
    // tip is at the pit, so the tip offset is the pit's world position.
    const auto first = ic::calibratePivotFromMarkers(sim.marker_frames, with(ic::PivotMethod::SPHERE));
    EXPECT_LT((first.tip_offset_mm - s.pivot_mm).norm(), 1e-9);
    EXPECT_LT((first.pivot_point_mm - s.pivot_mm).norm(), 1e-9);
}

// --- simulated truth with noise and outliers -------------------------------------------------

TEST(Pivot, RobustMeetsTheTargetWithOutliersWhereAlgebraicFails) {
    // 200 poses, +-30 deg, 0.02 mm / 0.01 deg (BRIEF section 5 noise), 5 % outlier poses.
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        ic::PivotSimulation s;
        s.outlier_fraction = 0.05;
        s.seed = seed;
        const auto sim = ic::simulatePivot(s);
        const auto robust = ic::calibratePivot(sim.poses, with(ic::PivotMethod::ROBUST));
        const auto algebraic = ic::calibratePivot(sim.poses, with(ic::PivotMethod::ALGEBRAIC));
        const auto sphere = ic::calibratePivot(sim.poses, sphereMean());
        EXPECT_LT(tipError(robust, s), 0.05) << "seed " << seed;
        EXPECT_LT((robust.pivot_point_mm - s.pivot_mm).norm(), 0.05) << "seed " << seed;
        EXPECT_GT(tipError(algebraic, s), 0.05) << "seed " << seed;
        // Every outlier is removed, and (nearly) nothing else.
        for (std::size_t i = 0; i < sim.poses.size(); ++i) {
            if (sim.outlier[i]) {
                EXPECT_FALSE(robust.residuals[i].used) << "seed " << seed << " pose " << i;
            }
        }
        EXPECT_GE(robust.samples_rejected, 10u);
        EXPECT_LE(robust.samples_rejected, 12u);
        EXPECT_EQ(robust.samples_used + robust.samples_rejected, 200u);
        EXPECT_EQ(robust.rejected.size(), robust.samples_rejected);
        EXPECT_GT(robust.rejection_threshold_mm, 0.0);
        EXPECT_GE(robust.iterations, 1);
        if (seed == 1) {
            RecordProperty("robust_tip_error_mm", std::to_string(tipError(robust, s)));
            RecordProperty("robust_rejected", std::to_string(robust.samples_rejected));
            RecordProperty("algebraic_tip_error_mm", std::to_string(tipError(algebraic, s)));
            RecordProperty("sphere_mean_tip_error_mm", std::to_string(tipError(sphere, s)));
        }
    }
}

TEST(Pivot, WithoutOutliersTheLeastSquaresMethodsMeetTheTarget) {
    ic::PivotSimulation s;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        s.seed = seed;
        const auto sim = ic::simulatePivot(s);
        for (const auto& v : variants()) {
            const auto r = ic::calibratePivot(sim.poses, v.options);
            // The paper's first-sample reference keeps that sample's noise (see the trend test).
            EXPECT_LT(tipError(r, s), v.name == "sphere_first_sample" ? 0.25 : 0.05) << v.name << " seed " << seed;
            // The RMS of the tip residuals is the noise at the tip: ~ sqrt(3 * 0.02^2 + 2 * (160 mm * 0.01 deg)^2).
            EXPECT_GT(r.rms_mm, 0.02) << v.name;
            EXPECT_LT(r.rms_mm, 0.08) << v.name;
            EXPECT_NEAR(r.rms_mm, r.rms_component_mm.norm(), 1e-12);
            EXPECT_NEAR(r.rotation_spread.max_deg, 30.0, 12.0);  // tilt up to 30 deg plus spin
            if (seed == 1) RecordProperty(v.name + "_tip_error_mm", std::to_string(tipError(r, s)));
        }
        EXPECT_LE(ic::calibratePivot(sim.poses, with(ic::PivotMethod::ROBUST)).samples_rejected, 2u);
    }
}

TEST(Pivot, ErrorFallsWithMorePosesAndLargerSpreadAndRisesWithNoise) {
    constexpr int kSeeds = 16;
    ic::PivotSimulation s;
    s.noise_position_mm = 0.1;
    s.noise_rotation_deg = 0.05;
    for (const auto& [name, options] : variants()) {
        std::vector<double> by_count;
        for (std::size_t n : {20, 60, 200, 600}) {
            s.poses = n;
            by_count.push_back(meanTipError(s, options, kSeeds));
            RecordProperty(name + "_tip_error_mm_poses_" + std::to_string(n), std::to_string(by_count.back()));
        }
        if (name == "sphere_first_sample") {
            // Eq. 10 as printed: the first sample's noise stays in every row, so more poses help little.
            EXPECT_GT(by_count.back(), 0.6 * by_count.front()) << name;
        } else {
            for (std::size_t k = 1; k < by_count.size(); ++k) EXPECT_LT(by_count[k], by_count[k - 1]) << name << " " << k;
            EXPECT_LT(by_count.back(), 0.4 * by_count.front()) << name;  // ~ 1/sqrt(n): 30x the poses, ~1/5.5 the error
        }

        s.poses = 200;
        std::vector<double> by_spread;
        for (double spread : {8.0, 16.0, 32.0}) {
            s.spread_deg = spread;
            by_spread.push_back(meanTipError(s, options, kSeeds));
            RecordProperty(name + "_tip_error_mm_spread_" + std::to_string(static_cast<int>(spread)),
                           std::to_string(by_spread.back()));
        }
        for (std::size_t k = 1; k < by_spread.size(); ++k) EXPECT_LT(by_spread[k], by_spread[k - 1]) << name << " " << k;
        s.spread_deg = 30.0;

        std::vector<double> by_noise;
        for (double noise : {0.01, 0.03, 0.1, 0.3}) {
            ic::PivotSimulation n = s;
            n.noise_position_mm = noise;
            n.noise_rotation_deg = noise / 2.0;
            by_noise.push_back(meanTipError(n, options, kSeeds));
            RecordProperty(name + "_tip_error_mm_noise_" + std::to_string(noise), std::to_string(by_noise.back()));
        }
        for (std::size_t k = 1; k < by_noise.size(); ++k) EXPECT_GT(by_noise[k], by_noise[k - 1]) << name << " " << k;
    }
}

// --- refusals --------------------------------------------------------------------------------

TEST(PivotRefusal, TooFewPosesSaysHowMany) {
    auto sim = ic::simulatePivot(noiseless());
    sim.poses.resize(2);
    auto e = refusalOf([&] { ic::calibratePivot(sim.poses, with(ic::PivotMethod::ALGEBRAIC)); });
    EXPECT_EQ(e.reason(), ic::RefusalReason::TOO_FEW_SAMPLES);
    EXPECT_TRUE(contains(e.what(), "needs at least 3 poses, got 2"));
    EXPECT_EQ(e.measured(), 2.0);
    EXPECT_EQ(e.required(), 3.0);

    sim.poses = ic::simulatePivot(noiseless()).poses;
    sim.poses.resize(5);
    e = refusalOf([&] { ic::calibratePivot(sim.poses, with(ic::PivotMethod::ROBUST)); });
    EXPECT_TRUE(contains(e.what(), "pivot calibration (robust) needs at least 8 poses, got 5"));
    e = refusalOf([&] { ic::calibratePivot({}, with(ic::PivotMethod::SPHERE)); });
    EXPECT_TRUE(contains(e.what(), "needs at least 4 poses, got 0"));

    ic::PivotOptions more = with(ic::PivotMethod::ALGEBRAIC);
    more.min_samples = 50;
    e = refusalOf([&] { ic::calibratePivot(sim.poses, more); });
    EXPECT_TRUE(contains(e.what(), "needs at least 50 poses, got 5"));
}

TEST(PivotRefusal, SmallSpreadNamesMeasuredAndMinimum) {
    ic::PivotSimulation s;
    s.spread_deg = 3.0;
    s.spin_deg = 0.0;
    const auto sim = ic::simulatePivot(s);
    for (auto m : {ic::PivotMethod::ALGEBRAIC, ic::PivotMethod::ROBUST, ic::PivotMethod::SPHERE}) {
        const auto e = refusalOf([&] { ic::calibratePivot(sim.poses, with(m)); });
        EXPECT_EQ(e.reason(), ic::RefusalReason::SMALL_ROTATION_SPREAD);
        EXPECT_GT(e.measured(), 2.5);
        EXPECT_LT(e.measured(), 3.5);
        EXPECT_EQ(e.required(), 10.0);
        EXPECT_TRUE(contains(e.what(), "rotation spread " + fixed2(e.measured()) + " deg"));
        EXPECT_TRUE(contains(e.what(), "below the minimum 10 deg"));
    }
    ic::PivotOptions o;
    o.min_rotation_spread_deg = 2.0;
    EXPECT_NO_THROW(ic::calibratePivot(sim.poses, o));
    // Marker input checks the same.
    const auto e = refusalOf([&] { ic::calibratePivotFromMarkers(sim.marker_frames, with(ic::PivotMethod::SPHERE)); });
    EXPECT_EQ(e.reason(), ic::RefusalReason::SMALL_ROTATION_SPREAD);
}

TEST(PivotRefusal, NaNPose) {
    auto sim = ic::simulatePivot(ic::PivotSimulation{});
    sim.poses[7].translation().y() = std::nan("");
    for (auto m : {ic::PivotMethod::ALGEBRAIC, ic::PivotMethod::ROBUST, ic::PivotMethod::SPHERE}) {
        const auto e = refusalOf([&] { ic::calibratePivot(sim.poses, with(m)); });
        EXPECT_EQ(e.reason(), ic::RefusalReason::NON_FINITE_INPUT);
        EXPECT_TRUE(contains(e.what(), "pose 7"));
        EXPECT_EQ(e.measured(), 7.0);
    }
    sim.marker_frames[3][1].x() = std::numeric_limits<double>::infinity();
    const auto e = refusalOf([&] { ic::calibratePivotFromMarkers(sim.marker_frames); });
    EXPECT_EQ(e.reason(), ic::RefusalReason::NON_FINITE_INPUT);
    EXPECT_TRUE(contains(e.what(), "marker 1 of frame 3"));
}

TEST(PivotRefusal, NonRigidPose) {
    auto sim = ic::simulatePivot(ic::PivotSimulation{});
    sim.poses[4].linear() *= 1.1;
    const auto e = refusalOf([&] { ic::calibratePivot(sim.poses); });
    EXPECT_EQ(e.reason(), ic::RefusalReason::INVALID_INPUT);
    EXPECT_TRUE(contains(e.what(), "pose 4 (0-based) is not a rigid transform"));
}

TEST(PivotRefusal, RankDeficientForIdenticalRotations) {
    ic::PivotSimulation s = noiseless();
    s.spread_deg = 0.0;
    s.spin_deg = 0.0;
    auto sim = ic::simulatePivot(s);
    // Identical rotations at different positions: the spread check comes first...
    for (std::size_t i = 0; i < sim.poses.size(); ++i) sim.poses[i].translation() += Eigen::Vector3d(0.1 * i, 0, 0);
    auto e = refusalOf([&] { ic::calibratePivot(sim.poses); });
    EXPECT_EQ(e.reason(), ic::RefusalReason::SMALL_ROTATION_SPREAD);
    EXPECT_TRUE(contains(e.what(), "rotation spread 0.00 deg"));
    // ...and with it disabled the system itself is refused.
    for (auto m : {ic::PivotMethod::ALGEBRAIC, ic::PivotMethod::ROBUST, ic::PivotMethod::SPHERE}) {
        ic::PivotOptions o = with(m);
        o.min_rotation_spread_deg = 0.0;
        e = refusalOf([&] { ic::calibratePivot(sim.poses, o); });
        EXPECT_EQ(e.reason(), ic::RefusalReason::RANK_DEFICIENT) << ic::toString(m);
        EXPECT_TRUE(contains(e.what(), "rank-deficient")) << e.what();
        EXPECT_LT(e.measured(), 1e-6);
    }
}

TEST(PivotRefusal, RankDeficientForRotationAboutOneAxis) {
    // A large spread, but every rotation about the same axis: the tip along that axis is
    // undetermined even though the spread check passes.
    const Eigen::Vector3d tip(5, -3, -150), pivot(10, 20, 800);
    std::vector<Eigen::Isometry3d> poses;
    for (int i = 0; i < 60; ++i) {
        Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
        p.linear() = Eigen::AngleAxisd((-40.0 + 80.0 * i / 59.0) * kRad, Eigen::Vector3d(0.3, 1, 0.2).normalized())
                         .toRotationMatrix();
        p.translation() = pivot - p.linear() * tip;
        poses.push_back(p);
    }
    for (auto m : {ic::PivotMethod::ALGEBRAIC, ic::PivotMethod::ROBUST}) {
        const auto e = refusalOf([&] { ic::calibratePivot(poses, with(m)); });
        EXPECT_EQ(e.reason(), ic::RefusalReason::RANK_DEFICIENT) << ic::toString(m);
        EXPECT_TRUE(contains(e.what(), "do not span two independent axes"));
    }
    // The sphere system too (the markers move on parallel circles).
    std::vector<std::vector<Eigen::Vector3d>> frames;
    for (const auto& p : poses) frames.push_back({p * Eigen::Vector3d(0, 0, 0), p * Eigen::Vector3d(40, 0, 0), p * Eigen::Vector3d(0, 40, 0)});
    auto e = refusalOf([&] { ic::calibratePivotFromMarkers(frames, with(ic::PivotMethod::SPHERE)); });
    EXPECT_EQ(e.reason(), ic::RefusalReason::RANK_DEFICIENT);
    e = refusalOf([&] { ic::sphereCentre(frames); });
    EXPECT_EQ(e.reason(), ic::RefusalReason::RANK_DEFICIENT);
}

TEST(PivotRefusal, MarkerInputShape) {
    const auto sim = ic::simulatePivot(noiseless());
    auto frames = sim.marker_frames;
    frames[5].pop_back();
    auto e = refusalOf([&] { ic::calibratePivotFromMarkers(frames); });
    EXPECT_EQ(e.reason(), ic::RefusalReason::INVALID_INPUT);
    EXPECT_TRUE(contains(e.what(), "marker frame 5 has 3 markers, frame 0 has 4"));
    frames = sim.marker_frames;
    for (auto& f : frames) f.resize(2);
    e = refusalOf([&] { ic::calibratePivotFromMarkers(frames); });
    EXPECT_TRUE(contains(e.what(), "at least 3 markers"));
    frames.resize(2);
    e = refusalOf([&] { ic::calibratePivotFromMarkers(frames, with(ic::PivotMethod::SPHERE)); });
    EXPECT_EQ(e.reason(), ic::RefusalReason::TOO_FEW_SAMPLES);
    EXPECT_TRUE(contains(e.what(), "needs at least 4 marker frames, got 2"));
}

TEST(Pivot, WarnsWhenRotationIsMostlyAboutOneAxis) {
    ic::PivotSimulation s;
    s.spread_deg = 1.0;
    s.spin_deg = 45.0;  // almost only spin about the shaft
    const auto sim = ic::simulatePivot(s);
    ic::PivotOptions o;
    o.rank_tolerance = 1e-9;
    const auto r = ic::calibratePivot(sim.poses, o);
    ASSERT_FALSE(r.warnings.empty());
    EXPECT_TRUE(contains(r.warnings.front(), "rotation mostly about one axis"));
}

// --- methods, names, JSON ----------------------------------------------------------------

TEST(Pivot, MethodNames) {
    for (auto m : {ic::PivotMethod::SPHERE, ic::PivotMethod::ALGEBRAIC, ic::PivotMethod::ROBUST}) {
        EXPECT_EQ(ic::parsePivotMethod(ic::toString(m)), m);
    }
    EXPECT_FALSE(ic::parsePivotMethod("ransac").has_value());
    EXPECT_EQ(ic::toString(ic::RefusalReason::SMALL_ROTATION_SPREAD), "small_rotation_spread");
}

TEST(Pivot, ResidualsAndJson) {
    ic::PivotSimulation s;
    s.outlier_fraction = 0.05;
    const auto sim = ic::simulatePivot(s);
    const auto r = ic::calibratePivot(sim.poses, with(ic::PivotMethod::ROBUST));
    ASSERT_EQ(r.residuals.size(), sim.poses.size());
    double sq = 0.0;
    for (const auto& e : r.residuals) {
        const Eigen::Vector3d expected = sim.poses[e.index] * r.tip_offset_mm - r.pivot_point_mm;
        EXPECT_LT((e.residual_mm - expected).norm(), 1e-9);
        EXPECT_NEAR(e.distance_mm, expected.norm(), 1e-9);
        if (e.used) sq += expected.squaredNorm();
        if (e.used) {
            EXPECT_LE(e.distance_mm, r.rejection_threshold_mm);
        } else {
            EXPECT_GT(e.distance_mm, r.rejection_threshold_mm);
        }
    }
    EXPECT_NEAR(r.rms_mm, std::sqrt(sq / static_cast<double>(r.samples_used)), 1e-12);

    const auto j = ic::toJson(r);
    for (const char* key : {"method", "tip_offset_mm", "pivot_point_mm", "rms_mm", "rms_component_mm", "samples_used",
                            "samples_rejected", "rotation_spread_deg", "warnings"}) {
        EXPECT_TRUE(j.contains(key)) << key;
    }
    EXPECT_EQ(j["method"], "robust");
    EXPECT_EQ(j["samples_rejected"], r.samples_rejected);
    EXPECT_DOUBLE_EQ(j["tip_offset_mm"][2].get<double>(), r.tip_offset_mm.z());
    EXPECT_FALSE(j.contains("residuals"));
    const auto jr = ic::toJson(r, true);
    ASSERT_EQ(jr["residuals"].size(), sim.poses.size());
    EXPECT_EQ(jr["residuals"][3]["index"], 3);
    EXPECT_EQ(jr["residuals"][3]["used"], r.residuals[3].used);
}

TEST(Pivot, RobustIsDeterministicAndCanStartFromTheFullFit) {
    ic::PivotSimulation s;
    s.outlier_fraction = 0.05;
    const auto sim = ic::simulatePivot(s);
    const auto a = ic::calibratePivot(sim.poses, with(ic::PivotMethod::ROBUST));
    const auto b = ic::calibratePivot(sim.poses, with(ic::PivotMethod::ROBUST));
    EXPECT_EQ(a.tip_offset_mm, b.tip_offset_mm);
    EXPECT_EQ(a.rejected, b.rejected);
    ic::PivotOptions plain = with(ic::PivotMethod::ROBUST);
    plain.robust.hypotheses = 0;  // iterative 3-sigma rejection from the full least-squares fit only
    const auto c = ic::calibratePivot(sim.poses, plain);
    EXPECT_LT(tipError(c, s), 0.05);
    EXPECT_GE(c.samples_rejected, 10u);
    plain.robust.rejection_sigma = 0.0;
    EXPECT_EQ(refusalOf([&] { ic::calibratePivot(sim.poses, plain); }).reason(), ic::RefusalReason::INVALID_INPUT);
}
