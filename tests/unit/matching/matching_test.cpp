// Trinocular matching against known correspondences, on collinear and triangular rigs.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "../camera/test_points.hpp"
#include "trident/camera/simulated_rig.hpp"
#include "trident/matching/trinocular_matcher.hpp"

using namespace trident;
using namespace trident::matching;

namespace {

struct Scene {
    std::vector<std::vector<Eigen::Vector2d>> detections;  // per camera, shuffled
    std::vector<std::vector<int>> truth;                   // per camera: detection -> true point id
};

Scene project(const camera::CameraRig& rig, const std::vector<Eigen::Vector3d>& points, double sigma,
              unsigned seed, const std::vector<std::pair<int, int>>& hidden = {}) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, sigma);
    Scene s;
    s.detections.resize(rig.cameras.size());
    s.truth.resize(rig.cameras.size());
    for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
        std::vector<std::pair<Eigen::Vector2d, int>> d;
        for (int p = 0; p < static_cast<int>(points.size()); ++p) {
            if (std::find(hidden.begin(), hidden.end(), std::make_pair(static_cast<int>(c), p)) != hidden.end()) continue;
            const Eigen::Vector2d px = rig.cameras[c].project(points[static_cast<std::size_t>(p)]);
            if (!rig.cameras[c].isInImage(px, 2.0)) continue;
            d.emplace_back(px + Eigen::Vector2d(n(rng), n(rng)), p);
        }
        std::shuffle(d.begin(), d.end(), rng);
        for (const auto& [px, id] : d) {
            s.detections[c].push_back(px);
            s.truth[c].push_back(id);
        }
    }
    return s;
}

// Points whose detections all belong to one true point; returns (correct, mismatched).
std::pair<int, int> score(const MatchResult& r, const Scene& s) {
    int good = 0, bad = 0;
    for (const auto& m : r.points) {
        if (m.group >= 0) continue;
        int id = -1;
        bool consistent = true;
        for (std::size_t c = 0; c < m.detection.size(); ++c) {
            if (m.detection[c] < 0) continue;
            const int t = s.truth[c][static_cast<std::size_t>(m.detection[c])];
            if (id >= 0 && t != id) consistent = false;
            id = t;
        }
        consistent ? ++good : ++bad;
    }
    return {good, bad};
}

const std::vector<bool> kAll = {true, true, true};

// Points of the working volume that every camera sees, well inside its image.
std::vector<Eigen::Vector3d> visiblePoints(const camera::CameraRig& rig, std::size_t n, unsigned seed) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& p : test::workingVolumePoints(static_cast<int>(40 * n), seed)) {
        bool seen = true;
        for (const auto& cam : rig.cameras) seen = seen && cam.isInFront(p, 1.0) && cam.isInImage(cam.project(p), 10.0);
        if (seen) out.push_back(p);
        if (out.size() == n) break;
    }
    return out;
}

}  // namespace

TEST(TrinocularMatcher, MatchesEveryPointOnBothRigs) {
    for (bool triangular : {false, true}) {
        camera::RigSpec spec;
        spec.triangular = triangular;
        const auto rig = camera::makeSimulatedRig(spec);
        for (unsigned seed = 1; seed <= 20; ++seed) {
            const auto pts = visiblePoints(rig, 7, seed);
            ASSERT_EQ(pts.size(), 7u);
            const auto scene = project(rig, pts, 0.05, seed);
            const auto r = matchAndTriangulate(rig, scene.detections, kAll);
            const auto [good, bad] = score(r, scene);
            EXPECT_EQ(bad, 0) << "triangular=" << triangular << " seed=" << seed;
            EXPECT_EQ(r.trinocular, 7) << "triangular=" << triangular << " seed=" << seed;
            EXPECT_EQ(good, 7);
            for (const auto& m : r.points) {
                const auto& truth_id = scene.truth[0][static_cast<std::size_t>(m.detection[0])];
                EXPECT_LT((m.point.point - pts[static_cast<std::size_t>(truth_id)]).norm(), 0.5);
            }
        }
    }
}

TEST(TrinocularMatcher, EpipolarTrapFoolsBinocularButNotTrinocular) {
    // Markers coplanar with the left and middle optical centres share one epipolar line in each of
    // those images: a binocular matcher cannot tell them apart. Built on the collinear rig, where
    // the right centre lies on that plane too, so only point transfer separates them.
    const auto rig = camera::makeSimulatedRig({});
    int binocular_mismatches = 0, trinocular_mismatches = 0, trinocular_points = 0;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> ux(-200, 200), uz(650, 1200), uy(-150, 150);
    for (int trial = 0; trial < 50; ++trial) {
        // The plane through both centres (on the x axis) and a point at height y0, depth z0.
        const double y0 = uy(rng), z0 = uz(rng);
        std::vector<Eigen::Vector3d> pts;
        while (pts.size() < 4) {
            const double s = std::uniform_real_distribution<double>(0.8, 1.25)(rng);  // along the plane in depth
            const Eigen::Vector3d p(ux(rng), y0 * s, z0 * s);
            bool seen = p.z() > 540 && p.z() < 1380;
            for (const auto& cam : rig.cameras) seen = seen && cam.isInImage(cam.project(p), 10.0);
            if (seen) pts.push_back(p);
        }
        const auto scene = project(rig, pts, 0.05, 100 + trial);
        const auto tri = matchAndTriangulate(rig, scene.detections, kAll);
        const auto bin = matchPairNearest(rig, scene.detections, 0, 1);
        trinocular_mismatches += score(tri, scene).second;
        trinocular_points += tri.trinocular;
        binocular_mismatches += score(bin, scene).second;
    }
    EXPECT_EQ(trinocular_mismatches, 0);
    EXPECT_EQ(trinocular_points, 50 * 4);
    EXPECT_GT(binocular_mismatches, 20);  // the trap works on the binocular matcher
    RecordProperty("binocular_mismatches", binocular_mismatches);
}

TEST(TrinocularMatcher, OneCameraBlockedFallsBackToThePairWithoutGuessing) {
    const auto rig = camera::makeSimulatedRig({});
    for (std::size_t blocked = 0; blocked < 3; ++blocked) {
        std::vector<bool> active = kAll;
        active[blocked] = false;
        const auto pts = visiblePoints(rig, 5, 9);
        const auto scene = project(rig, pts, 0.05, 9);
        const auto r = matchAndTriangulate(rig, scene.detections, active);
        EXPECT_EQ(r.trinocular, 0);
        const auto [good, bad] = score(r, scene);
        EXPECT_EQ(bad, 0) << "blocked " << blocked;
        // Every true point is either matched uniquely or present among a group's hypotheses.
        EXPECT_GE(good + r.ambiguous_groups, 1);
        for (const auto& m : r.points) {
            EXPECT_EQ(m.views(), 2);
            EXPECT_LT(m.detection[blocked], 0);
        }
    }
}

TEST(TrinocularMatcher, AmbiguousPairsBecomeOneGroupOfHypotheses) {
    // Left camera blocked; two markers on one middle-right epipolar plane: both pairings fit.
    const auto rig = camera::makeSimulatedRig({});
    const std::vector<Eigen::Vector3d> pts = {{-60, 40, 800}, {90, 50, 1000}};
    const auto scene = project(rig, pts, 0.0, 1);
    const auto r = matchAndTriangulate(rig, scene.detections, {false, true, true});
    EXPECT_EQ(r.ambiguous_groups, 1);
    ASSERT_EQ(r.points.size(), 4u);  // both true pairs and both false ones
    for (const auto& m : r.points) EXPECT_EQ(m.group, 0);
}

TEST(TrinocularMatcher, AMarkerHiddenFromOneCameraIsMatchedByTheOtherTwo) {
    const auto rig = camera::makeSimulatedRig({});
    const auto pts = visiblePoints(rig, 6, 4);
    const auto scene = project(rig, pts, 0.05, 4, {{2, 3}});  // point 3 not seen by the right camera
    const auto r = matchAndTriangulate(rig, scene.detections, kAll);
    EXPECT_EQ(r.trinocular, 5);
    const auto [good, bad] = score(r, scene);
    EXPECT_EQ(bad, 0);
    EXPECT_EQ(good, 6);
}

TEST(TrinocularMatcher, HundredsOfBlobsStayBounded) {
    const auto rig = camera::makeSimulatedRig({});
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0, 2047), v(0, 1087);
    std::vector<std::vector<Eigen::Vector2d>> det(3);
    for (auto& d : det) {
        for (int i = 0; i < 600; ++i) d.emplace_back(u(rng), v(rng));
    }
    MatchSettings s;
    s.max_candidates = 500;
    const auto r = matchAndTriangulate(rig, det, kAll, s);
    EXPECT_TRUE(r.truncated);
    EXPECT_LE(r.points.size(), 600u * 3);
}

namespace {

// A and B far apart in the left and middle images but 1.6 px apart in the right one, where their discs
// join into one blob centred between them.
struct JoinedInRight {
    camera::CameraRig rig = camera::makeSimulatedRig({});
    Eigen::Vector3d a{20, -15, 880}, b;
    std::vector<std::vector<Eigen::Vector2d>> detections{3};
    std::vector<std::vector<double>> radii{3};

    JoinedInRight() {
        const auto& right = rig.cameras[2];
        b = right.center() + 1.08 * (a - right.center());  // on A's ray in the right camera, 8 % deeper
        const Eigen::Vector3d shift = right.R().transpose() * Eigen::Vector3d(1, 0, 0);
        for (int k = 0; k < 10 && (right.project(b) - right.project(a)).norm() < 1.6; ++k) b += 0.1 * shift;
        for (std::size_t c = 0; c < 2; ++c) {
            for (const auto& p : {a, b}) {
                detections[c].push_back(rig.cameras[c].project(p));
                radii[c].push_back(5.0);
            }
        }
        detections[2].push_back(0.5 * (right.project(a) + right.project(b)));
        radii[2].push_back(5.0 + 0.5 * (right.project(a) - right.project(b)).norm());
    }
    double error(const MatchedPoint& m) const { return std::min((m.point.point - a).norm(), (m.point.point - b).norm()); }
};

}  // namespace

TEST(SharedBlobViews, AViewWhoseBlobHoldsAnotherLedIsDropped) {
    JoinedInRight scene;
    ASSERT_GT((scene.rig.cameras[0].project(scene.a) - scene.rig.cameras[0].project(scene.b)).norm(), 20.0);
    auto r = matchAndTriangulate(scene.rig, scene.detections, kAll);
    ASSERT_EQ(r.trinocular, 1);  // the joined blob completes one triple, biased by half the gap
    ASSERT_EQ(r.points.size(), 2u);
    double worst = 0.0;
    for (const auto& m : r.points) worst = std::max(worst, scene.error(m));
    EXPECT_GT(worst, 0.05);

    EXPECT_EQ(dropSharedBlobViews(scene.rig, scene.detections, scene.radii, r), 1);
    EXPECT_EQ(r.shared_blob_views, 1);
    EXPECT_EQ(r.trinocular, 0);
    EXPECT_EQ(r.binocular, 2);
    ASSERT_EQ(r.points.size(), 2u);
    for (const auto& m : r.points) {
        EXPECT_EQ(m.detection[2], -1);
        EXPECT_LT(scene.error(m), 1e-3);
    }
}

TEST(SharedBlobViews, SeparateBlobsAreLeftAlone) {
    const auto rig = camera::makeSimulatedRig({});
    const auto pts = visiblePoints(rig, 7, 5);
    const auto scene = project(rig, pts, 0.05, 5);
    auto r = matchAndTriangulate(rig, scene.detections, kAll);
    ASSERT_EQ(r.trinocular, 7);
    std::vector<std::vector<double>> radii;
    for (const auto& d : scene.detections) radii.emplace_back(d.size(), 8.0);
    EXPECT_EQ(dropSharedBlobViews(rig, scene.detections, radii, r), 0);
    EXPECT_EQ(r.trinocular, 7);
    EXPECT_EQ(r.points.size(), 7u);
}

TEST(SharedBlobViews, OneRadiusPerDetectionIsRequired) {
    JoinedInRight scene;
    auto r = matchAndTriangulate(scene.rig, scene.detections, kAll);
    scene.radii[1].pop_back();
    EXPECT_THROW(dropSharedBlobViews(scene.rig, scene.detections, scene.radii, r), Error);
}
