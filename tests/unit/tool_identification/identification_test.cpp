#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>

#include "scene.hpp"
#include "trident/tool_identification/identification.hpp"

using namespace trident;
using namespace trident::tool_identification;
using namespace trident::tool_identification::test;

namespace {

const ToolResult& find(const IdentificationResult& r, const std::string& name) {
    for (const auto& t : r.tools)
        if (t.name == name) return t;
    throw std::runtime_error("no result for " + name);
}

// Two poses whose tools keep clear of each other (no marker within 20 mm of the other tool's).
std::pair<Eigen::Isometry3d, Eigen::Isometry3d> separatedPoses(std::mt19937& rng, const ToolDefinition& a,
                                                               const ToolDefinition& b) {
    for (;;) {
        const auto pa = randomPose(rng), pb = randomPose(rng);
        bool clear = true;
        for (const auto& ma : a.markers)
            for (const auto& mb : b.markers) clear = clear && ((pa * ma) - (pb * mb)).norm() > 20.0;
        if (clear) return {pa, pb};
    }
}

// Wider than any distance tolerance the identifier uses in these tests (<= 0.29 mm).
constexpr double kOracleTolerance = 0.6;

}  // namespace

// Both shipped tools at random poses in the working volume with noise and reflections: always the
// right points, poses consistent with the predicted covariance, FRE as expected from the noise.
TEST(Identification, RandomPosesWithSpuriousPoints) {
    std::mt19937 rng(101);
    const std::vector<ToolDefinition> tools = {handpiece(), reference()};
    std::uniform_real_distribution<double> usigma(0.02, 0.05);
    const int trials = 300;
    double fre2_ratio[2] = {0, 0}, pose_mahal[2] = {0, 0}, tip_mahal = 0.0, worst_rot_deg = 0.0;
    int redrawn = 0;
    for (int trial = 0; trial < trials; ++trial) {
        const double sigma = usigma(rng);
        Eigen::Isometry3d ph, pr;
        Scene s;
        do {
            std::tie(ph, pr) = separatedPoses(rng, tools[0], tools[1]);
            s = Scene();
            s.addTool(tools[0], ph, sigma, rng);
            s.addTool(tools[1], pr, sigma, rng);
            std::vector<Eigen::Vector3d> near = {ph.translation(), pr.translation()};
            s.addSpurious(rng, 4 + trial % 5, sigma, near, 80.0);
            redrawn += s.hasCoincidence(tools, kOracleTolerance);
        } while (s.hasCoincidence(tools, kOracleTolerance));
        s.shuffle(rng);
        const auto result = identifyTools(tools, s.points);
        ASSERT_EQ(result.tools.size(), 2u);
        const Eigen::Isometry3d truth[2] = {ph, pr};
        for (std::size_t t = 0; t < 2; ++t) {
            const auto& r = result.tools[t];
            ASSERT_EQ(r.status, ToolStatus::OK) << "trial " << trial << " " << r.name << ": " << r.message;
            ASSERT_EQ(r.pointIndices(), s.truth[t]) << "trial " << trial << " " << r.name;
            ASSERT_TRUE(r.pose.has_value());
            EXPECT_EQ(r.pose->from(), tools[t].name);
            EXPECT_EQ(r.pose->to(), "tracker");
            EXPECT_EQ(r.markers_used, static_cast<int>(tools[t].markers.size()));
            EXPECT_NEAR(r.pose->rotation().determinant(), 1.0, 1e-12);
            ASSERT_TRUE(r.fit.has_covariance);
            const auto e = poseError(r.fit, truth[t]);
            const double m2 = e.dot(r.fit.pose_covariance.inverse() * e);
            EXPECT_LT(m2, 40.0) << "trial " << trial << " " << r.name;  // chi^2(6): P(> 40) ~ 5e-7
            pose_mahal[t] += m2;
            const double n = static_cast<double>(tools[t].markers.size());
            fre2_ratio[t] += r.fre_mm * r.fre_mm / (sigma * sigma * (3 * n - 6) / n);
            worst_rot_deg = std::max(worst_rot_deg, rotationErrorDeg(r.pose->rotation(), truth[t].linear()));
            EXPECT_LT((r.pose->translation() - truth[t].translation()).norm(), 1.0);
        }
        // Tip: error against the first-order covariance.
        const auto& h = result.tools[0];
        const auto tip = tipPosition(tools[0], *h.pose);
        const auto cov = tipCovariance(tools[0], h);
        ASSERT_TRUE(tip && cov);
        EXPECT_EQ(tip->frame, "tracker");
        const Eigen::Vector3d te = tip->p - ph * *tools[0].tip;
        tip_mahal += te.dot(cov->inverse() * te);
        EXPECT_EQ(result.unused_points.size(), s.points.size() - 7);
    }
    for (int t = 0; t < 2; ++t) {
        EXPECT_NEAR(fre2_ratio[t] / trials, 1.0, 0.2) << tools[static_cast<std::size_t>(t)].name;
        EXPECT_NEAR(pose_mahal[t] / trials, 6.0, 1.0) << tools[static_cast<std::size_t>(t)].name;
    }
    EXPECT_NEAR(tip_mahal / trials, 3.0, 0.6);
    EXPECT_LT(worst_rot_deg, 0.5);
    EXPECT_LT(redrawn, trials / 20);  // genuinely ambiguous scenes are rare
}

TEST(Identification, CamerasUsedIsTheUnionAndToToolPose) {
    std::mt19937 rng(102);
    const auto tool = handpiece();
    const auto pose = randomPose(rng);
    Scene s;
    const std::vector<std::vector<std::string>> cams = {{"left", "middle"}, {"middle", "right"}, {"left", "middle"}};
    for (std::size_t i = 0; i < 3; ++i) {
        const Eigen::Vector3d x = pose * tool.markers[i];
        s.add(x, x + gaussian(rng, 0.03), 0.03, cams[i]);
    }
    const auto r = identifyTools({tool}, s.points);
    const auto& t = r.tools.front();
    ASSERT_EQ(t.status, ToolStatus::OK) << t.message;
    EXPECT_EQ(t.cameras_used, (std::vector<std::string>{"left", "middle", "right"}));
    const ToolPose p = toToolPose(t);
    EXPECT_EQ(p.name, "handpiece");
    EXPECT_EQ(p.status, ToolStatus::OK);
    ASSERT_TRUE(p.pose && p.fre_mm);
    EXPECT_DOUBLE_EQ(*p.fre_mm, t.fre_mm);
    EXPECT_EQ(p.markers_used, 3);
    EXPECT_EQ(p.cameras_used, t.cameras_used);
    const auto axis = axisDirection(tool, *t.pose);
    ASSERT_TRUE(axis);
    EXPECT_LT((*axis - pose.linear() * tool.axis->normalized()).norm(), 0.01);
    const auto acov = axisCovariance(tool, t);
    ASSERT_TRUE(acov);
    EXPECT_LT(std::abs(axis->dot(*acov * *axis)), 1e-12);  // nothing along the direction
    EXPECT_FALSE(tipPosition(reference(), *t.pose));       // no tip
}

TEST(Identification, ReferenceWithOneHiddenMarkerIsPartiallyVisible) {
    std::mt19937 rng(103);
    const auto tool = reference();
    for (int trial = 0; trial < 200; ++trial) {
        const int hidden = trial % 4;
        const double sigma = 0.02 + 0.03 * (trial % 7) / 6.0;
        const auto pose = randomPose(rng);
        const Eigen::Vector3d hidden_pos = pose * tool.markers[static_cast<std::size_t>(hidden)];
        Scene s;
        do {
            s = Scene();
            s.addTool(tool, pose, sigma, rng, {hidden});
            s.addSpurious(rng, 6, sigma, {pose.translation()}, 80.0, {hidden_pos});
        } while (s.hasCoincidence({tool}, kOracleTolerance));
        s.shuffle(rng);
        const auto r = identifyTools({tool}, s.points);
        const auto& t = r.tools.front();
        ASSERT_EQ(t.status, ToolStatus::PARTIALLY_VISIBLE) << "trial " << trial << ": " << t.message;
        EXPECT_EQ(t.pointIndices(), s.truth.front());
        EXPECT_EQ(t.markers_used, 3);
        EXPECT_EQ(t.markers[static_cast<std::size_t>(hidden)].point_index, -1);
        ASSERT_TRUE(t.pose);
        const auto e = poseError(t.fit, pose);
        EXPECT_LT(e.dot(t.fit.pose_covariance.inverse() * e), 40.0) << "trial " << trial;
        // Where the pose puts the hidden marker.
        EXPECT_LT((t.markers[static_cast<std::size_t>(hidden)].fitted - hidden_pos).norm(), 0.5);
        EXPECT_NE(t.message.find("hidden"), std::string::npos);
    }
}

TEST(Identification, HandpieceWithOneHiddenMarkerIsMissing) {
    std::mt19937 rng(104);
    const auto tool = handpiece();
    for (int hidden = 0; hidden < 3; ++hidden) {
        const auto pose = randomPose(rng);
        Scene s;
        s.addTool(tool, pose, 0.03, rng, {hidden});
        s.addSpurious(rng, 5, 0.03, {pose.translation()}, 80.0);
        const auto r = identifyTools({tool}, s.points);
        const auto& t = r.tools.front();
        EXPECT_EQ(t.status, ToolStatus::MISSING) << t.message;
        EXPECT_FALSE(t.pose);
        EXPECT_EQ(t.markers_used, 0);
        EXPECT_FALSE(t.message.empty());
    }
}

// A marker seen 2 mm from where the template says: BAD_FIT, pose returned but flagged.
TEST(Identification, DisplacedMarkerOfReferenceIsBadFit) {
    std::mt19937 rng(105);
    const auto tool = reference();
    const std::vector<Eigen::Vector3d> directions = {{1, 1, 0}, {1, -1, 0}, {0, 1, 1}, {-1, 0, 1}};
    for (int trial = 0; trial < 40; ++trial) {
        const std::size_t moved = static_cast<std::size_t>(trial % 4);
        auto perturbed = tool;
        perturbed.markers[moved] += 2.0 * directions[static_cast<std::size_t>(trial / 4) % 4].normalized();
        const auto pose = randomPose(rng);
        Scene s;
        s.addTool(perturbed, pose, 0.03, rng);
        s.addSpurious(rng, 4, 0.03, {pose.translation()}, 80.0);
        s.shuffle(rng);
        const auto r = identifyTools({tool}, s.points);
        const auto& t = r.tools.front();
        ASSERT_EQ(t.status, ToolStatus::BAD_FIT) << "trial " << trial << ": " << t.message;
        ASSERT_TRUE(t.pose);
        EXPECT_GT(t.fre_mm, tool.max_fre_mm);
        EXPECT_EQ(t.pointIndices(), s.truth.front());
        EXPECT_FALSE(isUsable(t.status));
        EXPECT_NE(t.message.find("over the limit"), std::string::npos);
    }
}

TEST(Identification, DisplacedMarkerOfHandpiece) {
    std::mt19937 rng(106);
    // 2 mm in the plane: the distances no longer match, the three points are not the handpiece.
    auto far = handpiece();
    far.markers[2] += Eigen::Vector3d(2.0, 0.0, 0.0);
    const auto pose = randomPose(rng);
    Scene s;
    s.addTool(far, pose, 0.03, rng);
    EXPECT_EQ(identifyTools({handpiece()}, s.points).tools.front().status, ToolStatus::MISSING);
    // Within the distance tolerance but over a tight FRE limit: BAD_FIT.
    auto tight = handpiece();
    tight.max_fre_mm = 0.04;
    auto near = handpiece();
    near.markers[0] += Eigen::Vector3d(0.2, 0.0, 0.0);
    Scene n;
    n.addTool(near, pose, 0.0, rng);
    const auto r = identifyTools({tight}, n.points);
    EXPECT_EQ(r.tools.front().status, ToolStatus::BAD_FIT) << r.tools.front().message;
    EXPECT_TRUE(r.tools.front().pose);
}

// The mirror image of a (non-planar) template has the same distances but no proper rotation fits.
TEST(Identification, MirroredTemplateIsBadFit) {
    std::mt19937 rng(107);
    const auto tool = reference();
    auto mirrored = tool;
    for (auto& m : mirrored.markers) m.z() = -m.z();
    const auto pose = randomPose(rng);
    Scene s;
    s.addTool(mirrored, pose, 0.02, rng);
    const auto r = identifyTools({tool}, s.points);
    const auto& t = r.tools.front();
    EXPECT_EQ(t.status, ToolStatus::BAD_FIT) << t.message;
    ASSERT_TRUE(t.pose);
    EXPECT_NEAR(t.pose->rotation().determinant(), 1.0, 1e-12);
}

TEST(Identification, SymmetricToolIsAmbiguousAtRunTime) {
    std::mt19937 rng(108);
    ToolDefinition iso;
    iso.name = "iso";
    iso.markers = {{0, 0, 0}, {60, 0, 0}, {30, 40, 0}};
    const auto pose = randomPose(rng);
    Scene s;
    s.addTool(iso, pose, 0.03, rng);
    const auto r = identifyTools({iso}, s.points);
    const auto& t = r.tools.front();
    EXPECT_EQ(t.status, ToolStatus::AMBIGUOUS) << t.message;
    EXPECT_FALSE(t.pose);
    EXPECT_EQ(t.markers_used, 0);
    for (int i : t.pointIndices()) EXPECT_EQ(i, -1);
    EXPECT_GE(t.candidates, 2u);
    EXPECT_NE(t.message.find("no pose"), std::string::npos);
}

// A reflection that completes a second triangle of the template with two real markers: distances
// cannot tell the two triangles apart, so the tool is AMBIGUOUS, not guessed.
TEST(Identification, ReflectionCompletingASecondTriangleIsAmbiguous) {
    std::mt19937 rng(115);
    const auto tool = handpiece();
    for (int trial = 0; trial < 20; ++trial) {
        const auto pose = randomPose(rng);
        Scene s;
        s.addTool(tool, pose, 0.03, rng);
        // Markers 0 and 1 (75 mm apart) read as markers 1 and 0: the third point is where marker 2
        // would be for that labelling, i.e. marker 2 mirrored across the perpendicular bisector.
        const Eigen::Vector3d m2 = tool.markers[2];
        const Eigen::Vector3d mirrored(-5.0 - m2.x(), m2.y(), m2.z());  // bisector x = -2.5
        const Eigen::Vector3d x = pose * mirrored;
        s.add(x, x + gaussian(rng, 0.03), 0.03, {"left", "middle"});
        const auto r = identifyTools({tool}, s.points);
        const auto& t = r.tools.front();
        EXPECT_EQ(t.status, ToolStatus::AMBIGUOUS) << t.message;
        EXPECT_FALSE(t.pose);
    }
}

// Two hypotheses of one group for one marker, both within the noise: AMBIGUOUS, never a guess.
TEST(Identification, HypothesisGroupBothFittingIsAmbiguous) {
    std::mt19937 rng(109);
    const auto tool = handpiece();
    int ambiguous = 0;
    for (int trial = 0; trial < 30; ++trial) {
        const auto pose = randomPose(rng);
        Scene s;
        const double sigma = 0.03;
        for (std::size_t i = 0; i < 3; ++i) {
            const Eigen::Vector3d x = pose * tool.markers[i];
            if (i == 2) {
                s.add(x, x + gaussian(rng, sigma), sigma, {"left", "middle"}, 7);
                s.add(x, x + gaussian(rng, sigma), sigma, {"middle", "right"}, 7);
            } else {
                s.add(x, x + gaussian(rng, sigma), sigma);
            }
        }
        const auto r = identifyTools({tool}, s.points);
        const auto& t = r.tools.front();
        EXPECT_NE(t.status, ToolStatus::OK) << t.message;
        EXPECT_FALSE(isUsable(t.status));
        ambiguous += t.status == ToolStatus::AMBIGUOUS;
    }
    EXPECT_EQ(ambiguous, 30);
}

// The wrong hypothesis 0.6 mm off: within the (widened) distance tolerance, but clearly worse.
TEST(Identification, HypothesisGroupResolvedWhenOneFitsClearlyBetter) {
    std::mt19937 rng(110);
    const auto tool = handpiece();
    IdentificationOptions opt;
    opt.min_tolerance_mm = 1.0;  // let the wrong hypothesis through the distance test
    for (int trial = 0; trial < 30; ++trial) {
        const auto pose = randomPose(rng);
        Scene s;
        const double sigma = 0.03;
        int right = -1;
        for (std::size_t i = 0; i < 3; ++i) {
            const Eigen::Vector3d x = pose * tool.markers[i];
            if (i == 2) {
                // Along the tool's x axis (in plane): changes both distances from marker 2 by < 0.6 mm.
                const Eigen::Vector3d off = pose.linear() * Eigen::Vector3d(0.6, 0.0, 0.0);
                if (trial % 2) right = s.add(x, x + gaussian(rng, sigma), sigma, {"left", "middle"}, 3);
                s.add(x + off, x + off + gaussian(rng, sigma), sigma, {"middle", "right"}, 3);
                if (!(trial % 2)) right = s.add(x, x + gaussian(rng, sigma), sigma, {"left", "middle"}, 3);
            } else {
                s.add(x, x + gaussian(rng, sigma), sigma);
            }
        }
        const auto r = identifyTools({tool}, s.points, opt);
        const auto& t = r.tools.front();
        ASSERT_EQ(t.status, ToolStatus::OK) << "trial " << trial << ": " << t.message;
        EXPECT_EQ(t.candidates, 2u);  // both hypotheses passed the distance test
        EXPECT_EQ(t.markers[2].point_index, right);
        EXPECT_EQ(t.cameras_used, (std::vector<std::string>{"left", "middle", "right"}));
        // The unused hypothesis is neither claimed nor reused.
        EXPECT_EQ(r.unused_points.size(), 1u);
    }
}

// At most one point of a group: two markers whose points share a group cannot both be used.
TEST(Identification, HypothesisGroupExcludesItsOtherMembers) {
    std::mt19937 rng(111);
    {
        const auto tool = handpiece();
        const auto pose = randomPose(rng);
        Scene s;
        for (std::size_t i = 0; i < 3; ++i) {
            const Eigen::Vector3d x = pose * tool.markers[i];
            s.add(x, x + gaussian(rng, 0.03), 0.03, {"left", "middle"}, i < 2 ? 5 : -1);
        }
        EXPECT_EQ(identifyTools({tool}, s.points).tools.front().status, ToolStatus::MISSING);
    }
    {
        const auto tool = reference();
        const auto pose = randomPose(rng);
        Scene s;
        for (std::size_t i = 0; i < 4; ++i) {
            const Eigen::Vector3d x = pose * tool.markers[i];
            s.add(x, x + gaussian(rng, 0.03), 0.03, {"left", "middle"}, i == 0 || i == 3 ? 9 : -1);
        }
        const auto t = identifyTools({tool}, s.points).tools.front();
        // Only one of markers 0 and 3 may be used, and the hidden-marker probe may not add the other.
        EXPECT_EQ(t.status, ToolStatus::AMBIGUOUS) << t.message;  // dropping 0 or 3 fits equally well
    }
}

// Points are not shared between tools: the tool with more matched markers claims them first.
TEST(Identification, PointsAreNotReusedAcrossTools) {
    std::mt19937 rng(112);
    const auto ref = reference();
    ToolDefinition tri;
    tri.name = "tri";
    tri.markers = {ref.markers[0], ref.markers[1], ref.markers[2]};  // refused by validateToolSet
    const auto pose = randomPose(rng);
    Scene s;
    s.addTool(ref, pose, 0.03, rng);
    const auto r = identifyTools({tri, ref}, s.points);
    EXPECT_EQ(find(r, "reference").status, ToolStatus::OK) << find(r, "reference").message;
    EXPECT_EQ(find(r, "tri").status, ToolStatus::MISSING);
    EXPECT_NE(find(r, "tri").message.find("claimed"), std::string::npos) << find(r, "tri").message;
    EXPECT_TRUE(r.unused_points.empty());
}

// A cloud of 300 reflections and no tool: bounded, no crash, every tool MISSING.
TEST(Identification, ThreeHundredRandomPointsNoTool) {
    const std::vector<ToolDefinition> tools = {handpiece(), reference()};
    for (unsigned seed = 200; seed < 210; ++seed) {
        std::mt19937 rng(seed);
        Scene s;
        s.addSpurious(rng, 300, 0.05, {}, 0.0, {}, 0.0);
        const auto r = identifyTools(tools, s.points);
        for (const auto& t : r.tools) {
            EXPECT_EQ(t.status, ToolStatus::MISSING) << "seed " << seed << " " << t.name << ": " << t.message;
            EXPECT_FALSE(t.pose);
            EXPECT_FALSE(t.search_truncated);
        }
        EXPECT_EQ(r.unused_points.size(), 300u);
    }
}

// ... and with the tools among them, they are still found.
TEST(Identification, ToolsAmongThreeHundredRandomPoints) {
    const std::vector<ToolDefinition> tools = {handpiece(), reference()};
    for (unsigned seed = 300; seed < 305; ++seed) {
        std::mt19937 rng(seed);
        const auto [ph, pr] = separatedPoses(rng, tools[0], tools[1]);
        Scene s;
        s.addTool(tools[0], ph, 0.04, rng);
        s.addTool(tools[1], pr, 0.04, rng);
        s.addSpurious(rng, 300, 0.05, {}, 0.0);
        s.shuffle(rng);
        IdentificationOptions opt;
        opt.max_points = 310;  // 307 points (default bound 300)
        const auto r = identifyTools(tools, s.points, opt);
        EXPECT_NE(r.message.find("every marker of a tool must be seen"), std::string::npos) << r.message;
        for (std::size_t t = 0; t < 2; ++t) {
            EXPECT_EQ(r.tools[t].status, ToolStatus::OK) << "seed " << seed << ": " << r.tools[t].message;
            EXPECT_EQ(r.tools[t].pointIndices(), s.truth[t]);
        }
    }
}

// In a crowd of points a hidden marker is not allowed (three points match by chance too often).
TEST(Identification, HiddenMarkerNotAllowedInACrowd) {
    std::mt19937 rng(116);
    const auto tool = reference();
    const auto pose = randomPose(rng);
    Scene s;
    s.addTool(tool, pose, 0.03, rng, {2});
    s.addSpurious(rng, 150, 0.05, {}, 0.0, {pose * tool.markers[2]}, 5.0);
    const auto crowded = identifyTools({tool}, s.points);
    EXPECT_EQ(crowded.tools.front().status, ToolStatus::MISSING);
    EXPECT_NE(crowded.tools.front().message.find("all markers must be seen"), std::string::npos)
        << crowded.tools.front().message;
    IdentificationOptions opt;
    opt.max_points_partial = 200;
    const auto allowed = identifyTools({tool}, s.points, opt);
    EXPECT_EQ(allowed.tools.front().status, ToolStatus::PARTIALLY_VISIBLE) << allowed.tools.front().message;
    EXPECT_EQ(allowed.tools.front().pointIndices(), s.truth.front());
}

// A dense drape: the bounds stop the search and say so; nothing is reported as usable from it.
TEST(Identification, SearchBoundsAreReported) {
    std::mt19937 rng(113);
    const std::vector<ToolDefinition> tools = {handpiece(), reference()};
    Scene s;
    s.addTool(tools[1], randomPose(rng), 0.03, rng);
    s.addSpurious(rng, 400, 0.05, {}, 0.0, {}, 0.0);

    IdentificationOptions few_steps;
    few_steps.max_search_steps = 2000;
    few_steps.max_points = 1000;
    auto r = identifyTools(tools, s.points, few_steps);
    for (const auto& t : r.tools) {
        EXPECT_TRUE(t.search_truncated) << t.name;
        EXPECT_FALSE(isUsable(t.status)) << t.name << ": " << t.message;
        EXPECT_NE(t.message.find("search bound"), std::string::npos) << t.message;
    }

    IdentificationOptions few_points;
    few_points.max_points = 100;
    r = identifyTools(tools, s.points, few_points);
    EXPECT_NE(r.message.find("more than the bound of 100"), std::string::npos) << r.message;
    for (const auto& t : r.tools) {
        EXPECT_EQ(t.status, ToolStatus::MISSING);
        EXPECT_TRUE(t.search_truncated);
    }

    // Many assignments: a wide tolerance in a dense cluster.
    Scene dense;
    std::uniform_real_distribution<double> u(-60, 60);
    for (int i = 0; i < 300; ++i) {
        const Eigen::Vector3d x(u(rng), u(rng), 900 + u(rng));
        dense.add(x, x, 0.05);
    }
    IdentificationOptions wide;
    wide.min_tolerance_mm = 2.0;
    wide.max_candidates = 50;
    r = identifyTools(tools, dense.points, wide);
    for (const auto& t : r.tools) {
        EXPECT_FALSE(isUsable(t.status)) << t.name << ": " << t.message;
        EXPECT_TRUE(t.search_truncated) << t.name;
    }
}

TEST(Identification, BadInputIsIgnoredOrRefused) {
    std::mt19937 rng(114);
    const auto tool = handpiece();
    const auto pose = randomPose(rng);
    Scene s;
    s.addTool(tool, pose, 0.03, rng);
    MeasuredPoint nan;
    nan.index = 999;
    nan.position = Eigen::Vector3d(std::nan(""), 0, 900);
    s.points.push_back(nan);
    MeasuredPoint negative;
    negative.index = 998;
    negative.position = Eigen::Vector3d(0, 0, 900);
    negative.covariance = -Eigen::Matrix3d::Identity();
    s.points.push_back(negative);
    ToolDefinition two;
    two.name = "two";
    two.markers = {{0, 0, 0}, {10, 0, 0}};
    const auto r = identifyTools({tool, two}, s.points);
    EXPECT_EQ(r.points_rejected, 2u);
    EXPECT_EQ(r.tools[0].status, ToolStatus::OK);
    EXPECT_EQ(r.tools[1].status, ToolStatus::MISSING);
    EXPECT_NE(r.tools[1].message.find("invalid tool definition"), std::string::npos);
    EXPECT_TRUE(identifyTools({tool}, {}).tools.front().status == ToolStatus::MISSING);
    EXPECT_TRUE(identifyTools({}, s.points).tools.empty());
    // Exact points (zero covariance): unit weights, exact pose, no covariance.
    Scene exact;
    exact.addTool(tool, pose, 0.0, rng);
    const auto e = identifyTools({tool}, exact.points).tools.front();
    ASSERT_EQ(e.status, ToolStatus::OK) << e.message;
    EXPECT_LT((e.pose->matrix().matrix() - pose.matrix()).norm(), 1e-9);
    EXPECT_FALSE(tipCovariance(tool, e));
}
