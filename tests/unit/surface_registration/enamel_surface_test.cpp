// The enamel surface against the phantom's analytic crowns (sampled by the held-out trace
// simulator, which does not use the extraction), and the extraction's errors.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "phantom_fixture.hpp"
#include "trident/phantom/trace.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::surface_registration {
namespace {

using test::sharedPhantom;

std::vector<int> allTeeth() { return {31, 32, 33, 34, 35, 36, 37, 41, 42, 43, 44, 45, 47}; }

TEST(EnamelSurface, FindsEveryToothAndRejectsTheBeads) {
    const auto& s = sharedPhantom();
    std::cout << "phantom " << s.phantom_seconds << " s, enamel surface extraction " << s.surface.extractionSeconds()
              << " s at " << test::kVoxelMm << " mm voxels: " << s.surface.teeth() << " teeth, "
              << s.surface.triangles().size() << " triangles, level " << s.surface.surfaceLevelHu() << " HU\n";
    ::testing::Test::RecordProperty("extraction_seconds", std::to_string(s.surface.extractionSeconds()));
    EXPECT_EQ(s.surface.teeth(), 13);
    // The eight 1.5 mm beads (3000 HU) are components of the enamel mask, too small for teeth.
    ASSERT_EQ(s.surface.rejected().size(), s.phantom.truth.fiducials_mm.size());
    for (const auto& r : s.surface.rejected()) EXPECT_NE(r.find("too small for a tooth"), std::string::npos) << r;
    EXPECT_NEAR(s.surface.surfaceLevelHu(), 0.5 * (2400.0 - 1000.0), 5.0);
    EXPECT_EQ(s.surface.points().size(), s.surface.normals().size());
    EXPECT_EQ(s.surface.triangles().size(), s.surface.triangleComponents().size());
    // Every component's centroid is near one tooth's crown (the beads and the tube are not teeth).
    for (const auto& c : s.surface.components()) {
        double best = 1e9;
        for (const auto& t : s.phantom.truth.teeth) best = std::min(best, (c.centroid_mm - t.crown_mm).head<2>().norm());
        EXPECT_LT(best, 0.5) << "component " << c.index;
        EXPECT_GT(c.triangles, 0);
    }
}

TEST(EnamelSurface, MatchesTheAnalyticCrowns) {
    const auto& s = sharedPhantom();
    phantom::TraceSimulationOptions o;
    o.teeth = allTeeth();
    o.points_per_tooth = 300;
    o.noise_mm = 0.0;
    const auto truth = phantom::simulateTrace(s.phantom.truth, o);
    double sum2 = 0.0, worst = 0.0, dot = 0.0;
    std::map<int, std::set<int>> components_of_tooth;
    for (std::size_t i = 0; i < truth.surface_image.size(); ++i) {
        const ClosestPoint c = s.surface.closest(truth.surface_image[i]);
        sum2 += c.distance_mm * c.distance_mm;
        worst = std::max(worst, c.distance_mm);
        dot += c.normal.dot(truth.normal_image[i]);
        components_of_tooth[truth.tooth_fdi[i]].insert(c.component);
    }
    const double n = static_cast<double>(truth.surface_image.size());
    const double rms = std::sqrt(sum2 / n);
    std::cout << "surface against the analytic crowns: RMS " << rms << " mm, worst " << worst
              << " mm, mean normal agreement " << dot / n << "\n";
    // Voxel quantisation of the phantom's painted crowns (0.3 mm voxels): measured RMS 0.04, worst 0.15.
    EXPECT_LT(rms, 0.06);
    EXPECT_LT(worst, 0.25);
    EXPECT_GT(dot / n, 0.97);  // outward normals
    // Each tooth lies on one component of its own.
    std::set<int> seen;
    for (const auto& [fdi, comps] : components_of_tooth) {
        EXPECT_EQ(comps.size(), 1u) << "tooth " << fdi;
        EXPECT_TRUE(seen.insert(*comps.begin()).second) << "tooth " << fdi << " shares a component";
    }
}

TEST(EnamelSurface, RoiLimitsTheTeeth) {
    const auto& jaw = test::sharedJaw(test::kFastVoxelMm);
    EnamelSurfaceOptions o;
    o.roi = Box{Eigen::Vector3d(-40, -10, -5), Eigen::Vector3d(-0.5, 60, 10)};  // the patient's right
    const EnamelSurface right = extractEnamelSurface(jaw.volume, o);
    EXPECT_EQ(right.teeth(), 6);  // 41..45, 47
    for (const auto& p : right.points()) EXPECT_LT(p.x(), 1.0);
}

TEST(EnamelSurface, RefusesAnEmptyVolumeAndOneWithoutEnamel) {
    const auto message = [](const auto& f) {
        try {
            f();
        } catch (const ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message([] { extractEnamelSurface(trident::Volume{}); }).find("empty"), std::string::npos);

    trident::Volume soft;
    soft.dims = Eigen::Vector3i(20, 20, 20);
    soft.spacing = Eigen::Vector3d::Constant(0.5);
    soft.voxels.assign(8000, 40);
    const std::string none = message([&] { extractEnamelSurface(soft); });
    EXPECT_NE(none.find("no enamel"), std::string::npos) << none;

    trident::Volume bead = soft;  // one small bright blob: not a tooth
    for (int k = 9; k < 11; ++k)
        for (int j = 9; j < 11; ++j)
            for (int i = 9; i < 11; ++i) bead.voxels[static_cast<std::size_t>(i + 20 * (j + 20 * k))] = 3000;
    const std::string small = message([&] { extractEnamelSurface(bead); });
    EXPECT_NE(small.find("no enamel component of tooth size"), std::string::npos) << small;

    trident::Volume broken = soft;
    broken.voxels.resize(10);
    EXPECT_NE(message([&] { extractEnamelSurface(broken); }).find("dimensions"), std::string::npos);

    EnamelSurfaceOptions bad;
    bad.smoothing_sigma_mm = -1;
    EXPECT_NE(message([&] { extractEnamelSurface(soft, bad); }).find("smoothing_sigma_mm"), std::string::npos);
}

}  // namespace
}  // namespace trident::surface_registration
