// Geometry of the jaw phantom checked in the voxels against its own ground truth.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "probe.hpp"
#include "trident/phantom/phantom.hpp"
#include "trident/sdk/errors.hpp"

namespace {

using trident::phantom::Phantom;
using trident::phantom::PhantomOptions;
using trident::test::forBall;
using trident::test::sampleHu;

const Phantom& coarse() {  // 0.5 mm voxels, default noise
    static const Phantom p = trident::phantom::generateJawPhantom({.seed = 7, .voxel_mm = 0.5, .noise_hu = 20.0});
    return p;
}

// Weighted centroid of the bead around `guess`: weights are HU above the local background (the mean of
// a shell around the bead), over a ball that holds the bead and its partial-volume edge.
Eigen::Vector3d beadCentroid(const trident::Volume& v, const Eigen::Vector3d& guess, double bead_radius) {
    double bg = 0;
    int n = 0;
    forBall(v, guess, bead_radius + 1.55, [&](const Eigen::Vector3d& p, double hu) {
        if ((p - guess).norm() >= bead_radius + 0.85) bg += hu, ++n;
    });
    bg /= n;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double w = 0;
    forBall(v, guess, bead_radius + 0.7, [&](const Eigen::Vector3d& p, double hu) {
        sum += (hu - bg) * p;
        w += hu - bg;
    });
    return sum / w;
}

TEST(PhantomGeometry, BeadCentroidsInTheVolumeMatchTheTruth) {
    const auto& p = coarse();
    ASSERT_EQ(p.truth.fiducials_mm.size(), 8u);
    EXPECT_DOUBLE_EQ(p.truth.bead_diameter_mm, 1.5);
    double worst = 0;
    for (const auto& c : p.truth.fiducials_mm) {
        double peak = -1e9;
        forBall(p.volume, c, 0.5, [&](const Eigen::Vector3d&, double hu) { peak = std::max(peak, hu); });
        EXPECT_GT(peak, 2000.0) << "no radio-opaque bead at " << c.transpose();
        // Start from a guess off by a voxel fraction, as a detector would.
        Eigen::Vector3d found = c + Eigen::Vector3d(0.1, -0.1, 0.05);
        for (int it = 0; it < 2; ++it) found = beadCentroid(p.volume, found, 0.75);
        worst = std::max(worst, (found - c).norm());
        EXPECT_LT((found - c).norm(), 0.05) << "bead at " << c.transpose() << " found at " << found.transpose();
    }
    RecordProperty("worst_bead_centroid_error_um", static_cast<int>(std::lround(worst * 1000)));
}

TEST(PhantomGeometry, BeadsAreTheLayoutAtTheTubePose) {
    const auto& t = coarse().truth;
    const auto file = trident::phantom::loadFiducialLayout(TRIDENT_SOURCE_DIR "/resources/fiducials/u_tube.json");
    const auto builtin = trident::phantom::uTubeLayout();
    EXPECT_EQ(file.name, "u_tube");
    EXPECT_DOUBLE_EQ(file.bead_diameter_mm, builtin.bead_diameter_mm);
    ASSERT_EQ(file.beads_mm.size(), builtin.beads_mm.size());
    ASSERT_EQ(file.beads_mm.size(), t.fiducials_mm.size());
    for (std::size_t i = 0; i < file.beads_mm.size(); ++i) {
        EXPECT_LT((file.beads_mm[i] - builtin.beads_mm[i]).norm(), 1e-9) << "bead " << i;
        EXPECT_LT((t.tube_to_image * file.beads_mm[i] - t.fiducials_mm[i]).norm(), 1e-9) << "bead " << i;
    }
    // The pose is a proper, non-trivial rigid motion: distances kept, positions moved.
    EXPECT_TRUE(t.tube_to_image.linear().isUnitary(1e-12));
    EXPECT_GT((t.fiducials_mm[0] - file.beads_mm[0]).norm(), 0.5);
}

TEST(PhantomGeometry, BeadsAreSpreadAndSurroundThe46SiteFromAbove) {
    const auto& t = coarse().truth;
    const auto& b = t.fiducials_mm;
    // Not coplanar: the smallest principal spread of the beads is well above zero.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& x : b) mean += x;
    mean /= static_cast<double>(b.size());
    Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
    for (const auto& x : b) s += (x - mean) * (x - mean).transpose();
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(s / double(b.size())).eigenvalues();
    EXPECT_GT(std::sqrt(ev.x()), 0.5);
    EXPECT_GT(std::sqrt(ev.z()), 15.0);
    // Seen along the implant axis the site is inside the beads' convex hull: it is on the inner side of
    // some edge in every direction, i.e. a point of the hull lies beyond it in each of 36 directions.
    const Eigen::Vector2d site = t.site46_crest_mm.head<2>();
    for (int k = 0; k < 36; ++k) {
        const double a = k * M_PI / 18.0;
        const Eigen::Vector2d d(std::cos(a), std::sin(a));
        double reach = -1e9;
        for (const auto& x : b) reach = std::max(reach, (x.head<2>() - site).dot(d));
        EXPECT_GT(reach, 1.0) << "direction " << k * 10 << " deg";
    }
}

TEST(PhantomGeometry, CanalRunsInsideTheBone) {
    const auto& p = coarse();
    const auto& c = p.truth.canal_path_mm;
    ASSERT_GE(c.size(), 10u);
    EXPECT_GT(p.truth.canal_radius_mm, 1.0);
    EXPECT_LT(c.front().x(), 0.0) << "the right canal is at x < 0 (LPS)";
    for (std::size_t i = 0; i < c.size(); ++i) {
        const Eigen::Vector3d tangent = (c[std::min(i + 1, c.size() - 1)] - c[i > 0 ? i - 1 : 0]).normalized();
        const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
        const Eigen::Vector3d side = tangent.cross(up).normalized();
        double inside = 0;
        int n = 0;
        forBall(p.volume, c[i], 0.6, [&](const Eigen::Vector3d&, double hu) { inside += hu, ++n; });
        EXPECT_LT(inside / n, 150.0) << "canal point " << i << " is not soft tissue";
        const double r = p.truth.canal_radius_mm + 1.0;
        for (const Eigen::Vector3d& d : {up, Eigen::Vector3d(-up), side, Eigen::Vector3d(-side)}) {
            EXPECT_GT(sampleHu(p.volume, c[i] + r * d), 250.0) << "no bone next to canal point " << i;
        }
    }
}

TEST(PhantomGeometry, Tooth46IsMissingAndItsNeighboursArePresent) {
    const auto& p = coarse();
    const auto& t = p.truth;
    std::vector<int> fdi;
    for (const auto& tooth : t.teeth) fdi.push_back(tooth.fdi);
    EXPECT_EQ(std::count(fdi.begin(), fdi.end(), 46), 0);
    for (const int n : {31, 32, 33, 34, 35, 36, 37, 41, 42, 43, 44, 45, 47}) {
        EXPECT_EQ(std::count(fdi.begin(), fdi.end(), n), 1) << "tooth " << n;
    }
    // No tooth material (above cortical bone) in a 3 mm cylinder from 10 mm below the crest to 6 mm above.
    double peak = -1e9, above = 0, below = 0;
    int n_above = 0, n_below = 0;
    for (double d = -6.0; d <= 10.0; d += 0.25) {
        const Eigen::Vector3d q = t.site46_crest_mm + d * t.site46_axis;
        forBall(p.volume, q, 3.0, [&](const Eigen::Vector3d& x, double hu) {
            if (std::abs((x - q).dot(t.site46_axis)) > 0.13) return;
            peak = std::max(peak, hu);
            if (d <= -1.0) above += hu, ++n_above;
            if (d >= 1.0 && d <= 8.0) below += hu, ++n_below;
        });
    }
    EXPECT_LT(peak, 1700.0);
    EXPECT_LT(above / n_above, -900.0) << "air above the edentulous ridge";
    EXPECT_GT(below / n_below, 300.0) << "bone below the crest";
    for (const auto& tooth : t.teeth) {
        if (tooth.fdi != 45 && tooth.fdi != 47) continue;
        const Eigen::Vector3d axis = (tooth.crown_mm - tooth.apex_mm).normalized();
        double crown = 0, root = 0;
        int nc = 0, nr = 0;
        forBall(p.volume, tooth.crown_mm - 3.0 * axis, 1.2, [&](const Eigen::Vector3d&, double hu) { crown += hu, ++nc; });
        forBall(p.volume, tooth.apex_mm + 3.0 * axis, 0.8, [&](const Eigen::Vector3d&, double hu) { root += hu, ++nr; });
        EXPECT_GT(crown / nc, 2000.0) << "crown of " << tooth.fdi;
        EXPECT_GT(root / nr, 1700.0) << "root of " << tooth.fdi;
        // A neighbour is on its side of the site, within a molar's width of it.
        const double gap = (tooth.crown_mm - t.site46_crest_mm).head<2>().norm();
        EXPECT_GT(gap, 4.0);
        EXPECT_LT(gap, 12.0);
    }
}

TEST(PhantomGeometry, CrestAndBoneHeightAt46AreWhereTheImageShowsThem) {
    const auto& p = coarse();
    const auto& t = p.truth;
    ASSERT_NEAR(t.site46_axis.norm(), 1.0, 1e-12);
    // Walk down the axis: the bone surface is where HU crosses the air/cortex midpoint, the canal top
    // where it falls below the cancellous/soft-tissue midpoint.
    double crest = NAN, canal = NAN;
    for (double d = -4.0; d < 25.0 && std::isnan(canal); d += 0.01) {
        const double hu = sampleHu(p.volume, t.site46_crest_mm + d * t.site46_axis);
        if (std::isnan(crest) && hu > 250.0) crest = d;
        if (!std::isnan(crest) && d > crest + 3.0 && hu < 220.0) canal = d;
    }
    ASSERT_FALSE(std::isnan(crest));
    ASSERT_FALSE(std::isnan(canal));
    EXPECT_NEAR(crest, 0.0, 0.35);
    EXPECT_NEAR(canal - crest, t.site46_bone_height_mm, 0.5);
    EXPECT_GT(t.site46_bone_height_mm, 9.0);
    EXPECT_LT(t.site46_bone_height_mm, 12.0);
}

TEST(PhantomGeometry, CorticalShellAndCancellousCore) {
    const auto& p = coarse();
    // On the axis at 46: ~1.5-2 mm of cortical bone at the crest, cancellous below.
    const auto& t = p.truth;
    double cortex = 0, core = 0;
    int nc = 0, nk = 0;
    forBall(p.volume, t.site46_crest_mm + 0.9 * t.site46_axis, 0.4, [&](const Eigen::Vector3d&, double hu) { cortex += hu, ++nc; });
    forBall(p.volume, t.site46_crest_mm + 5.0 * t.site46_axis, 1.0, [&](const Eigen::Vector3d&, double hu) { core += hu, ++nk; });
    EXPECT_NEAR(cortex / nc, trident::phantom::kCorticalHu, 150.0);
    EXPECT_NEAR(core / nk, trident::phantom::kCancellousHu, 30.0);
}

TEST(PhantomDeterminism, SameSeedSameVoxelsOtherSeedOtherNoise) {
    const PhantomOptions o{.seed = 11, .voxel_mm = 1.0, .noise_hu = 20.0};
    const auto a = trident::phantom::generateJawPhantom(o);
    const auto b = trident::phantom::generateJawPhantom(o);
    auto o2 = o;
    o2.seed = 12;
    const auto c = trident::phantom::generateJawPhantom(o2);
    EXPECT_EQ(a.volume.voxels, b.volume.voxels);
    EXPECT_EQ(a.truth.series_uid, b.truth.series_uid);
    ASSERT_EQ(a.volume.voxels.size(), c.volume.voxels.size());
    std::size_t differ = 0;
    double sum = 0, sum2 = 0;
    for (std::size_t i = 0; i < a.volume.voxels.size(); ++i) {
        const double d = a.volume.voxels[i] - c.volume.voxels[i];
        differ += d != 0;
        sum += d;
        sum2 += d * d;
    }
    const double n = static_cast<double>(a.volume.voxels.size());
    EXPECT_GT(differ / n, 0.8);
    // Same geometry, independent noise: the difference has zero mean and sd near sqrt(2) * 20 HU
    // (a little less where air is clamped at -1024).
    EXPECT_NEAR(sum / n, 0.0, 1.0);
    EXPECT_NEAR(std::sqrt(sum2 / n), std::sqrt(2.0) * 20.0, 5.0);
    EXPECT_NE(a.truth.series_uid, c.truth.series_uid);
    EXPECT_NE(a.truth.study_uid, c.truth.study_uid);
    EXPECT_EQ(a.truth.fiducials_mm, c.truth.fiducials_mm);
}

TEST(PhantomDeterminism, NoiseFreeVolumeHoldsOnlyMaterialValuesAwayFromBeads) {
    const auto p = trident::phantom::generateJawPhantom({.seed = 1, .voxel_mm = 1.0, .noise_hu = 0.0});
    using namespace trident::phantom;
    const std::vector<double> materials{kAirHu, kSoftTissueHu, kCancellousHu, kCorticalHu, kDentineHu, kEnamelHu, kTubeHu};
    std::size_t blended = 0;
    for (const auto v : p.volume.voxels) {
        if (std::find(materials.begin(), materials.end(), double(v)) == materials.end()) ++blended;
    }
    // Only partial-volume bead voxels hold other values: a few tens per bead at 1 mm.
    EXPECT_GT(blended, 8u);
    EXPECT_LT(blended, 8u * 40u);
    // Every material is present.
    for (const double m : materials) {
        EXPECT_NE(std::find(p.volume.voxels.begin(), p.volume.voxels.end(), static_cast<std::int16_t>(m)),
                  p.volume.voxels.end())
            << m << " HU";
    }
}

TEST(PhantomOptions, VolumeGeometryFollowsTheVoxelSize) {
    const auto p = trident::phantom::generateJawPhantom({.seed = 1, .voxel_mm = 0.8, .noise_hu = 5.0});
    const auto& v = p.volume;
    EXPECT_EQ(v.modality, "CT");
    EXPECT_EQ(v.series_uid, p.truth.series_uid);
    EXPECT_TRUE(v.direction.isIdentity());
    EXPECT_EQ(v.spacing, Eigen::Vector3d::Constant(0.8));
    EXPECT_EQ(static_cast<std::size_t>(v.dims.prod()), v.voxels.size());
    // Field of view about 74 x 60 x 44 mm holding every tooth, bead and the canal.
    const Eigen::Vector3d extent = v.spacing.cwiseProduct(v.dims.cast<double>());
    EXPECT_NEAR(extent.x(), 74.0, 0.8);
    EXPECT_NEAR(extent.y(), 60.0, 0.8);
    EXPECT_NEAR(extent.z(), 44.0, 0.8);
    const Eigen::Vector3d lo = v.origin, hi = v.origin + v.spacing.cwiseProduct((v.dims - Eigen::Vector3i::Ones()).cast<double>());
    auto inside = [&](const Eigen::Vector3d& x) { return (x.array() > lo.array() + 1).all() && (x.array() < hi.array() - 1).all(); };
    for (const auto& b : p.truth.fiducials_mm) EXPECT_TRUE(inside(b));
    for (const auto& c : p.truth.canal_path_mm) EXPECT_TRUE(inside(c));
    for (const auto& t : p.truth.teeth) EXPECT_TRUE(inside(t.crown_mm) && inside(t.apex_mm)) << t.fdi;
}

TEST(PhantomOptions, BadOptionsAreRefusedNamingTheField) {
    try {
        trident::phantom::generateJawPhantom({.seed = 1, .voxel_mm = 0.01, .noise_hu = 20});
        FAIL() << "accepted 0.01 mm voxels";
    } catch (const trident::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("voxel_mm"), std::string::npos) << e.what();
    }
    try {
        trident::phantom::generateJawPhantom({.seed = 1, .voxel_mm = 0.5, .noise_hu = -1});
        FAIL() << "accepted negative noise";
    } catch (const trident::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("noise_hu"), std::string::npos) << e.what();
    }
    EXPECT_THROW(trident::phantom::generateJawPhantom({.seed = 1, .voxel_mm = NAN, .noise_hu = 20}), trident::ConfigError);
}

}  // namespace
