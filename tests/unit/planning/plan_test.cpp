// Plans on the bone block (block_volume.hpp): the checks against closed-form truth.
#include <gtest/gtest.h>

#include <cmath>
#include <Eigen/Geometry>
#include <map>
#include <numbers>

#include "../config_error.hpp"
#include "block_volume.hpp"
#include "trident/planning/plan.hpp"
#include "trident/sdk/errors.hpp"

namespace pl = trident::planning;
using namespace trident::test;

namespace {

pl::ImplantLibraryEntry implant(double diameter, double length) {
    pl::ImplantLibraryEntry e;
    e.spec = {"Generic bone-level", "T-" + std::to_string(diameter) + "x" + std::to_string(length), diameter, length};
    e.platform_mm = diameter;
    e.line = "test";
    return e;
}

pl::Anatomy canalOnly() {
    pl::Anatomy a;
    for (double y = -15; y <= 15; y += 5) a.nerve_canal_mm.emplace_back(0, y, kCanalZ);
    a.nerve_canal_radius_mm = kCanalRadius;
    return a;
}

const trident::Finding& finding(const trident::ImplantPlan& p, const std::string& name) {
    const auto* f = pl::findFinding(p, name);
    if (!f) throw std::runtime_error("no finding " + name);
    return *f;
}

// Vertical implant (apex towards -z) with its platform at (x, y, z_entry).
trident::ImplantPlan vertical(const trident::Volume& v, double diameter, double length, double x, double y,
                              double z_entry) {
    return pl::makePlan(v, implant(diameter, length), {x, y, z_entry}, {x, y, z_entry - 1});
}

using trident::test::errorOf;

}  // namespace

class BoneBlock : public ::testing::Test {
protected:
    static void SetUpTestSuite() { volume_ = new trident::Volume(boneBlock()); }
    static void TearDownTestSuite() {
        delete volume_;
        volume_ = nullptr;
    }
    static const trident::Volume& v() { return *volume_; }
    static trident::Volume* volume_;
};
trident::Volume* BoneBlock::volume_ = nullptr;

TEST_F(BoneBlock, MakePlanPlacesTheApexAtTheCatalogueLengthAndBindsTheSeries) {
    const auto p = pl::makePlan(v(), implant(4.1, 10), {1, 2, 0}, {1, 2 + 3, -4});
    EXPECT_EQ(p.series_uid, v().series_uid);
    EXPECT_NEAR((p.apex_mm - p.entry_mm).norm(), 10.0, 1e-12);
    EXPECT_LT(((p.apex_mm - p.entry_mm).normalized() - Eigen::Vector3d(0, 0.6, -0.8)).norm(), 1e-12);
    EXPECT_NE(errorOf([&] { pl::makePlan(v(), implant(4.1, 10), {1, 2, 0}, {1, 2, 0}); }).find("coincides"),
              std::string::npos);
    const auto msg = errorOf([&] { pl::makePlan(v(), implant(4.1, 10), {0, 0, 3}, {0, 0, 30}); });
    EXPECT_NE(msg.find("/apex_mm"), std::string::npos) << msg;
    EXPECT_NE(msg.find("outside the volume"), std::string::npos) << msg;
}

TEST_F(BoneBlock, APlanOfAnotherSeriesIsRefusedNamingBothUids) {
    auto p = vertical(v(), 4.1, 10, 0, 0, 0);
    p.series_uid = "1.2.3.999";
    const auto msg = errorOf([&] { pl::checkPlan(v(), p, canalOnly()); });
    EXPECT_NE(msg.find("1.2.3.999"), std::string::npos) << msg;
    EXPECT_NE(msg.find(v().series_uid), std::string::npos) << msg;
    const auto ok = pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 0), canalOnly());
    EXPECT_EQ(finding(ok, "series").severity, "info");
}

TEST_F(BoneBlock, NerveDistanceIsInfoWarningAndErrorAtTheAnalyticValues) {
    // Apex 10 mm below the crest; the canal's top is at kCanalZ + r = -12.8: 2.8 mm.
    auto p = pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 0), canalOnly());
    EXPECT_NEAR(finding(p, "nerve_distance").value, 2.8, 1e-6);
    EXPECT_EQ(finding(p, "nerve_distance").severity, "info");
    // 12 mm: 0.8 mm, under the 2 mm margin.
    p = pl::checkPlan(v(), vertical(v(), 4.1, 12, 0, 0, 0), canalOnly());
    EXPECT_NEAR(finding(p, "nerve_distance").value, 0.8, 1e-6);
    EXPECT_EQ(finding(p, "nerve_distance").severity, "warning");
    // Platform 2.5 mm deep, apex at z = -14.5: the canal's axis is 0.5 mm inside the implant -> -(0.5 + 1.2).
    p = pl::checkPlan(v(), vertical(v(), 4.1, 12, 0, 0, -2.5), canalOnly());
    EXPECT_NEAR(finding(p, "nerve_distance").value, -1.7, 1e-6);
    EXPECT_EQ(finding(p, "nerve_distance").severity, "error");
    EXPECT_EQ(finding(p, "apex_in_bone").severity, "error");  // the apex sits in the canal
    EXPECT_EQ(pl::worstSeverity(p), "error");
    // Beside the canal: an implant 5 mm to the side reaching below it.
    p = pl::checkPlan(v(), vertical(v(), 3.3, 12, 5.0, 0, -4), canalOnly());
    EXPECT_NEAR(finding(p, "nerve_distance").value, 5.0 - 1.65 - 1.2, 1e-6);
    // Margins are parameters.
    pl::SafetyMargins strict;
    strict.nerve_mm = 3.0;
    p = pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 0), canalOnly(), strict);
    EXPECT_EQ(finding(p, "nerve_distance").severity, "warning");
    // No canal traced: the check says so.
    p = pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 0), {});
    EXPECT_EQ(finding(p, "nerve_distance").severity, "warning");
    EXPECT_TRUE(std::isnan(finding(p, "nerve_distance").value));
}

TEST_F(BoneBlock, CoverageIsCompleteInBoneAndDropsByTheExposedAreaAboveTheCrest) {
    auto p = pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 0), canalOnly());
    EXPECT_GT(finding(p, "bone_coverage").value, 0.995);
    EXPECT_EQ(finding(p, "bone_coverage").severity, "info");
    // Platform 3 mm above the crest: 3 of the 10 mm of wall and shell are in air; the apex faces are in bone.
    p = pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 3), canalOnly());
    const double r = 2.05, s = r + pl::kCoverageShellMm, pi = std::numbers::pi;
    const double wall = 2 * pi * (r + s) * 10, faces = pi * (r * r + s * s);
    const double expected = (wall * 0.7 + faces) / (wall + faces);
    EXPECT_NEAR(finding(p, "bone_coverage").value, expected, 0.02);
    EXPECT_EQ(finding(p, "bone_coverage").severity, "warning");
    EXPECT_EQ(finding(p, "apex_in_bone").severity, "info");
    // Out of the side of the ridge: the implant's centre 5 mm off the mid-line of a 12 mm wide ridge.
    const auto side = pl::checkPlan(v(), vertical(v(), 4.1, 10, 5.0, 0, 0), canalOnly());
    EXPECT_LT(finding(side, "bone_coverage").value, 0.85);
    EXPECT_NEAR(finding(side, "bone_thickness").value, 0.0, 1e-12);
    EXPECT_EQ(finding(side, "bone_thickness").severity, "warning");
}

TEST_F(BoneBlock, BoneThicknessIsTheDistanceToTheNearerRidgeWall) {
    // Centred: 6 - 2.05 = 3.95 mm each side (within half a voxel of partial volume).
    auto p = pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 0), canalOnly());
    EXPECT_NEAR(finding(p, "bone_thickness").value, kHalfWidth - 2.05, 0.3);
    EXPECT_EQ(finding(p, "bone_thickness").severity, "info");
    // 3.5 mm off: 0.45 mm to the near wall, under the 1 mm minimum.
    p = pl::checkPlan(v(), vertical(v(), 4.1, 10, 3.5, 0, 0), canalOnly());
    EXPECT_NEAR(finding(p, "bone_thickness").value, kHalfWidth - 3.5 - 2.05, 0.3);
    EXPECT_EQ(finding(p, "bone_thickness").severity, "warning");
    // Bone beyond the apex: from z = -10 down to the canal's top at -12.8.
    p = pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 0), canalOnly());
    EXPECT_NEAR(finding(p, "apex_in_bone").value, 2.8, 0.3);
}

TEST_F(BoneBlock, ToothDistancesOnePerNeighbourWithItsFdi) {
    auto a = canalOnly();
    a.teeth.push_back({45, {0, 8, 2}, {0, 8, -12}, 3.0});     // 8 - 2.05 - 3 = 2.95
    a.teeth.push_back({47, {0, -6.5, 2}, {0, -6.5, -12}, 3.0});  // 6.5 - 2.05 - 3 = 1.45 < 1.5
    a.teeth.push_back({36, {0, -40, 2}, {0, -40, -12}, 3.0});  // far: not a neighbour
    const auto p = pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 0), a);
    std::map<std::string, const trident::Finding*> by_tooth;
    for (const auto& f : p.findings) {
        if (f.name != "tooth_distance") continue;
        for (const std::string fdi : {"45", "47", "36"})
            if (f.message.find("tooth " + fdi) != std::string::npos) by_tooth[fdi] = &f;
    }
    ASSERT_EQ(by_tooth.size(), 2u);
    EXPECT_NEAR(by_tooth["45"]->value, 2.95, 1e-6);
    EXPECT_EQ(by_tooth["45"]->severity, "info");
    EXPECT_NEAR(by_tooth["47"]->value, 1.45, 1e-6);
    EXPECT_EQ(by_tooth["47"]->severity, "warning");
    // A tooth root tilted into the implant site: the root apex 1 mm inside the implant wall.
    const pl::Anatomy::Tooth tilted{44, {0, 10, 2}, {0, 1.05, -6}, 0.5};
    EXPECT_LT(pl::toothDistanceMm(p, tilted), 0.0);
    // Only the nearest tooth when none is within range.
    pl::Anatomy far = canalOnly();
    far.teeth.push_back({36, {0, -40, 2}, {0, -40, -12}, 3.0});
    far.teeth.push_back({37, {0, -50, 2}, {0, -50, -12}, 3.0});
    const auto q = pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 0), far);
    int n = 0;
    for (const auto& f : q.findings) n += f.name == "tooth_distance";
    EXPECT_EQ(n, 1);
    EXPECT_NEAR(finding(q, "tooth_distance").value, 40 - 2.05 - 3, 1e-6);
}

TEST_F(BoneBlock, ImplantDistancesAndTheirSeries) {
    auto a = canalOnly();
    a.other_implants.push_back(vertical(v(), 4.1, 10, 0, 7.0, 0));  // 7 - 4.1 = 2.9 < 3 mm
    auto p = pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 0), a);
    EXPECT_NEAR(finding(p, "implant_distance").value, 2.9, 1e-6);
    EXPECT_EQ(finding(p, "implant_distance").severity, "warning");
    a.other_implants[0] = vertical(v(), 3.3, 8, 0, 1.0, 0);  // overlapping
    p = pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 0), a);
    EXPECT_EQ(finding(p, "implant_distance").severity, "error");
    a.other_implants[0].series_uid = "4.5.6";
    const auto msg = errorOf([&] { pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 0), a); });
    EXPECT_NE(msg.find("/other_implants/0/series_uid"), std::string::npos) << msg;
    p = pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 0), canalOnly());
    EXPECT_EQ(finding(p, "implant_distance").severity, "info");
    EXPECT_TRUE(std::isnan(finding(p, "implant_distance").value));
}

TEST_F(BoneBlock, ALengthThatDiffersFromTheCatalogueIsAFinding) {
    auto p = vertical(v(), 4.1, 10, 0, 0, 0);
    EXPECT_EQ(finding(pl::checkPlan(v(), p, canalOnly()), "implant_length").severity, "info");
    p.apex_mm.z() -= 0.5;
    const auto c = pl::checkPlan(v(), p, canalOnly());
    EXPECT_EQ(finding(c, "implant_length").severity, "warning");
    EXPECT_NEAR(finding(c, "implant_length").value, 0.5, 1e-9);
    p.apex_mm.z() += 0.45;  // within 0.1 mm
    EXPECT_EQ(finding(pl::checkPlan(v(), p, canalOnly()), "implant_length").severity, "info");
}

TEST_F(BoneBlock, EveryCheckIsANamedFindingAndRecheckingReplacesThem) {
    auto p = pl::checkPlan(v(), vertical(v(), 4.1, 10, 0, 0, 0), canalOnly());
    for (const std::string name : {"series", "implant_length", "nerve_distance", "tooth_distance", "implant_distance",
                                   "bone_coverage", "bone_thickness", "apex_in_bone"}) {
        EXPECT_NE(pl::findFinding(p, name), nullptr) << name;
    }
    const auto n = p.findings.size();
    p = pl::checkPlan(v(), p, canalOnly());
    EXPECT_EQ(p.findings.size(), n);
}

TEST(PlanOnObliqueVolume, TheChecksDoNotDependOnTheVoxelGrid) {
    // The same block sampled on a rotated, anisotropic grid gives the same findings.
    const Eigen::Matrix3d rot =
        Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
    const auto oblique = makeVolume({90, 90, 90}, {0.45, 0.5, 0.4}, rot * Eigen::Vector3d(-20, -20, -20) +
                                                                       Eigen::Vector3d(0, 0, -8),
                                    rot, blockHu);
    const auto plain = boneBlock();
    auto plan_plain = vertical(plain, 4.1, 10, 0, 0, 1.5);
    auto plan_obl = vertical(oblique, 4.1, 10, 0, 0, 1.5);
    plan_obl.series_uid = oblique.series_uid;
    const auto a = pl::checkPlan(plain, plan_plain, canalOnly());
    const auto b = pl::checkPlan(oblique, plan_obl, canalOnly());
    EXPECT_NEAR(finding(a, "bone_coverage").value, finding(b, "bone_coverage").value, 0.02);
    EXPECT_NEAR(finding(a, "bone_thickness").value, finding(b, "bone_thickness").value, 0.35);
    EXPECT_NEAR(finding(a, "nerve_distance").value, finding(b, "nerve_distance").value, 1e-9);
}
