// Trace registration on the phantom against the simulator's truth: accuracy at the 46 implant site
// over random reference poses and noise seeds, the predicted error, and every refusal.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>

#include "phantom_fixture.hpp"
#include "trident/phantom/trace.hpp"
#include "trident/surface_registration/result_json.hpp"
#include "trident/surface_registration/trace.hpp"

namespace trident::surface_registration {
namespace {

using test::kFastVoxelMm;
using test::kVoxelMm;
using test::sharedPhantom;

struct Case {
    phantom::SimulatedTrace trace;
    TraceLandmarks landmarks;
};

Case makeCase(std::uint64_t seed, phantom::TraceSimulationOptions o = {}, double voxel_mm = kFastVoxelMm) {
    o.seed = seed;
    o.reference_to_image = phantom::randomPose(seed);
    Case c;
    c.trace = phantom::simulateTrace(test::sharedJaw(voxel_mm).truth, o);
    c.landmarks = {c.trace.landmarks_image, c.trace.landmarks_reference};
    return c;
}

std::vector<Eigen::Vector3d> siteTargets() {
    const auto& t = test::sharedJaw(kFastVoxelMm).truth;  // the geometry does not depend on the voxel
    return {t.site46_crest_mm, t.site46_crest_mm + 10.0 * t.site46_axis};
}

// Error of the registration at an image-frame point: where it puts the point's reference-frame twin.
double errorAt(const TraceResult& r, const Case& c, const Eigen::Vector3d& x) {
    return (r.reference_to_image.applyToPoint(c.trace.reference_to_image.inverse() * x) - x).norm();
}

TraceRefusalReason refusal(const Case& c, const TraceOptions& o = {}) {
    try {
        registerTrace(sharedPhantom(kFastVoxelMm).surface, c.trace.points_reference, c.landmarks, siteTargets(), o);
    } catch (const TraceRefused& e) {
        std::cout << toString(e.reason()) << ": " << e.what() << "\n";
        return e.reason();
    }
    ADD_FAILURE() << "the trace was accepted";
    return TraceRefusalReason::INVALID_INPUT;
}

TEST(TraceRegistration, AccurateAtTheImplantSiteOverSeeds) {
#ifdef TRIDENT_UNDER_SANITIZERS
    const int seeds = 4;
    std::cout << "sanitizer build: " << seeds << " seeds instead of 20\n";
#else
    const int seeds = 20;
#endif
    std::vector<double> errors, predicted;
    double worst = 0.0, min_ratio = 1.0;
    for (int seed = 1; seed <= seeds; ++seed) {
        const Case c = makeCase(static_cast<std::uint64_t>(seed), {}, kVoxelMm);
        const TraceResult r = registerTrace(sharedPhantom(kVoxelMm).surface, c.trace.points_reference, c.landmarks, siteTargets());
        EXPECT_EQ(r.reference_to_image.from(), "reference");
        EXPECT_EQ(r.reference_to_image.to(), "image");
        EXPECT_TRUE(r.converged);
        EXPECT_EQ(r.teeth_traced, 4);
        EXPECT_LT(r.surface_rms_mm, 0.15);
        EXPECT_EQ(r.points_used + r.points_rejected, 600);
        EXPECT_GT(r.conditioning.ratio, 3.0 * TraceOptions{}.min_conditioning);  // well clear of DEGENERATE
        min_ratio = std::min(min_ratio, r.conditioning.ratio);
        for (std::size_t k = 0; k < 2; ++k) {
            const double e = errorAt(r, c, siteTargets()[k]);
            errors.push_back(e);
            predicted.push_back(r.targets[k].predicted_tre_mm);
            worst = std::max(worst, e);
        }
    }
    const double n = static_cast<double>(errors.size());
    const double mean = std::accumulate(errors.begin(), errors.end(), 0.0) / n;
    double var = 0.0, sum2 = 0.0, pred2 = 0.0;
    for (std::size_t i = 0; i < errors.size(); ++i) {
        var += (errors[i] - mean) * (errors[i] - mean);
        sum2 += errors[i] * errors[i];
        pred2 += predicted[i] * predicted[i];
    }
    const double std_dev = std::sqrt(var / (n - 1.0));
    const double rms = std::sqrt(sum2 / n), pred_rms = std::sqrt(pred2 / n);
    std::cout << "error at the 46 site (crest and 10 mm deep) over " << seeds << " seeds: mean " << mean << " mm, std "
              << std_dev << ", worst " << worst << "; RMS " << rms << " against predicted RMS " << pred_rms << "; smallest conditioning " << min_ratio << "\n";
    ::testing::Test::RecordProperty("site_error_mean_mm", std::to_string(mean));
    ::testing::Test::RecordProperty("site_error_worst_mm", std::to_string(worst));
    // Measured (0.3 mm voxels, 0.1 mm noise): mean 0.06, worst 0.13; the product target is 0.2 mean.
    EXPECT_LT(mean, 0.1);
    EXPECT_LT(worst, 0.2);
    // The prediction covers the tracing noise only (the surface's own error adds to the actual).
    EXPECT_GT(rms / pred_rms, 0.7);
    EXPECT_LT(rms / pred_rms, 3.0);
}

TEST(TraceRegistration, RejectsLiftedPointsAndStaysAccurate) {
    phantom::TraceSimulationOptions o;
    o.outlier_fraction = 0.05;
    const Case c = makeCase(31, o);
    const TraceResult r = registerTrace(sharedPhantom(kFastVoxelMm).surface, c.trace.points_reference, c.landmarks, siteTargets());
    int outliers = 0;
    for (bool b : c.trace.outlier) outliers += b;
    EXPECT_GE(r.points_rejected, outliers);
    EXPECT_LT(r.surface_rms_mm, 0.15);
    for (const auto& x : siteTargets()) EXPECT_LT(errorAt(r, c, x), 0.2);
}

TEST(TraceRegistration, RefusesATraceOfOneTooth) {
    phantom::TraceSimulationOptions o;
    o.teeth = {45};
    o.points_per_tooth = 300;
    EXPECT_EQ(refusal(makeCase(2, o)), TraceRefusalReason::TOO_FEW_TEETH);
}

TEST(TraceRegistration, RefusesAFlatTraceNamingTheFreeDirections) {
    phantom::TraceSimulationOptions o;
    o.teeth = {47, 45, 44};
    o.flat = true;
    const Case c = makeCase(3, o);
    try {
        registerTrace(sharedPhantom(kFastVoxelMm).surface, c.trace.points_reference, c.landmarks, siteTargets());
        FAIL() << "a flat trace was accepted";
    } catch (const TraceRefused& e) {
        std::cout << e.what() << "\n";
        EXPECT_EQ(e.reason(), TraceRefusalReason::DEGENERATE);
        // Of the two in-plane shifts and the turn about the normal, the rims of the discs constrain
        // at most one above the limit.
        EXPECT_GE(e.fit().conditioning.weak_directions.size(), 2u);
        EXPECT_LT(e.fit().conditioning.ratio, TraceOptions{}.min_conditioning);
        EXPECT_NE(std::string(e.what()).find("translation along"), std::string::npos);
    }
}

TEST(TraceRegistration, RefusesBadInput) {
    phantom::TraceSimulationOptions few;
    few.points_per_tooth = 20;
    EXPECT_EQ(refusal(makeCase(4, few)), TraceRefusalReason::TOO_FEW_POINTS);

    Case nan = makeCase(5);
    nan.trace.points_reference[17].y() = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(refusal(nan), TraceRefusalReason::NON_FINITE_INPUT);

    Case repeated = makeCase(6);
    const auto copy = repeated.trace.points_reference;
    repeated.trace.points_reference.insert(repeated.trace.points_reference.end(), copy.begin(), copy.end());
    EXPECT_EQ(refusal(repeated), TraceRefusalReason::DUPLICATE_POINTS);

    Case two = makeCase(7);
    two.landmarks.image_mm.pop_back();
    two.landmarks.tracker_mm.pop_back();
    EXPECT_EQ(refusal(two), TraceRefusalReason::TOO_FEW_LANDMARKS);

    Case line = makeCase(8);  // the third landmark midway between the other two
    line.landmarks.image_mm[2] = 0.5 * (line.landmarks.image_mm[0] + line.landmarks.image_mm[1]);
    line.landmarks.tracker_mm[2] = 0.5 * (line.landmarks.tracker_mm[0] + line.landmarks.tracker_mm[1]);
    EXPECT_EQ(refusal(line), TraceRefusalReason::COLLINEAR_LANDMARKS);

    TraceOptions bad;
    bad.trim_fraction = 0.2;
    EXPECT_EQ(refusal(makeCase(9), bad), TraceRefusalReason::INVALID_INPUT);

    const Case c = makeCase(10);
    try {
        registerTrace(EnamelSurface{}, c.trace.points_reference, c.landmarks);
        ADD_FAILURE() << "an empty surface was accepted";
    } catch (const TraceRefused& e) {
        EXPECT_EQ(e.reason(), TraceRefusalReason::INVALID_INPUT);
    }
}

TEST(TraceRegistration, WrongLandmarksAreNeverAcceptedSilently) {
    const std::vector<TraceRefusalReason> expected = {
        TraceRefusalReason::NOT_CONVERGED, TraceRefusalReason::TOO_MANY_REJECTED, TraceRefusalReason::POOR_FIT,
        TraceRefusalReason::LANDMARK_MISMATCH};
    const auto check = [&](const Case& c, const std::string& what) {
        SCOPED_TRACE(what);
        const TraceRefusalReason r = refusal(c);
        EXPECT_NE(std::find(expected.begin(), expected.end(), r), expected.end()) << toString(r);
    };
    Case swapped = makeCase(11);  // landmarks 1 and 3 touched in the wrong order
    std::swap(swapped.landmarks.tracker_mm[0], swapped.landmarks.tracker_mm[2]);
    check(swapped, "swapped");
    Case rotated = makeCase(12);  // every landmark touched in the wrong order
    std::rotate(rotated.landmarks.tracker_mm.begin(), rotated.landmarks.tracker_mm.begin() + 1,
                rotated.landmarks.tracker_mm.end());
    check(rotated, "rotated");
    Case shifted = makeCase(13);  // the tracker landmarks 8 mm off (another tooth)
    for (auto& p : shifted.landmarks.tracker_mm) p += Eigen::Vector3d(8.0, 0.0, 0.0);
    check(shifted, "shifted");
    Case one_off = makeCase(14);  // one landmark 10 mm off
    one_off.landmarks.tracker_mm[1] += Eigen::Vector3d(0.0, 10.0, 0.0);
    check(one_off, "one off");
}

TEST(TraceRegistration, JsonCarriesTheFigures) {
    const Case c = makeCase(15);
    const TraceOptions o;
    const TraceResult r = registerTrace(sharedPhantom(kFastVoxelMm).surface, c.trace.points_reference, c.landmarks, siteTargets(), o);
    const nlohmann::json j = toJson(r, o);
    EXPECT_TRUE(j.at("accepted").get<bool>());
    EXPECT_EQ(j.at("transform").at("from"), "reference");
    EXPECT_EQ(j.at("transform").at("to"), "image");
    ASSERT_EQ(j.at("transform").at("matrix").size(), 16u);
    EXPECT_DOUBLE_EQ(j.at("transform").at("matrix")[3].get<double>(), r.reference_to_image.matrix().translation().x());
    EXPECT_DOUBLE_EQ(j.at("surface_rms_mm").get<double>(), r.surface_rms_mm);
    EXPECT_EQ(j.at("points_used").get<int>(), r.points_used);
    EXPECT_EQ(j.at("points_rejected").get<int>(), r.points_rejected);
    EXPECT_EQ(j.at("conditioning").at("eigenvalues").size(), 6u);
    ASSERT_EQ(j.at("targets").size(), 2u);
    EXPECT_DOUBLE_EQ(j.at("targets")[1].at("predicted_tre_mm").get<double>(), r.targets[1].predicted_tre_mm);

    phantom::TraceSimulationOptions one;
    one.teeth = {44};
    one.points_per_tooth = 300;
    const Case bad = makeCase(16, one);
    try {
        registerTrace(sharedPhantom(kFastVoxelMm).surface, bad.trace.points_reference, bad.landmarks, siteTargets(), o);
        FAIL();
    } catch (const TraceRefused& e) {
        const nlohmann::json k = toJson(e, o);
        EXPECT_FALSE(k.at("accepted").get<bool>());
        EXPECT_EQ(k.at("reason"), "too_few_teeth");
        EXPECT_EQ(k.at("fit").at("teeth_traced").get<int>(), 1);
        EXPECT_FALSE(k.contains("transform"));
    }
}

}  // namespace
}  // namespace trident::surface_registration
