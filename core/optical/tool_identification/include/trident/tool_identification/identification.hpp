#pragma once
// Identification of rigid marker tools among triangulated points, and their poses.
//
// Search. For each tool an interpretation tree assigns to marker 0, 1, ... a measured point or
// "hidden" (at most one hidden marker, only for tools with >= 4 markers, and only while there are
// at most max_points_partial points). A branch survives
// only if every pair of assigned markers satisfies |d_measured - d_model| <= tol_ij, with
//     tol_ij = clamp(k * sqrt(u^T (Sigma_i + Sigma_j) u), min_tolerance_mm, max_tolerance_mm),
// u the unit vector between the two points (the distance's own standard deviation), no point
// used twice and at most one point of a hypothesis group used. Every surviving complete
// assignment is fitted (rigid_fit.hpp). The search is bounded: at most max_points points (more:
// every tool MISSING, with the reason), max_search_steps point tests and max_candidates
// assignments per tool (exceeded: the tool is not reported as valid, with the reason).
//
// Hidden-marker probe: for every assignment with a hidden marker, the nearest point within
// hidden_marker_probe_mm of where its fit puts that marker (no point twice, groups respected)
// completes it into an all-marker assignment. This recovers a marker that the distance test left
// out by noise, and turns a marker that is seen but displaced (a bent template, a knocked marker)
// into an all-marker fit whose FRE then says BAD_FIT, instead of a PARTIALLY_VISIBLE pose from a
// damaged tool. (A reflection within that radius of a really hidden marker also gives BAD_FIT:
// conservative.) 3-marker tools have no probe: a marker displaced beyond the distance tolerance
// leaves them MISSING.
//
// Decision (per tool, among the assignments whose points are still free):
//   * assignments using all markers are preferred to assignments with one hidden;
//   * the best (lowest FRE) over tool.max_fre_mm -> BAD_FIT (pose returned, flagged);
//   * another assignment under the limit with FRE <= ambiguity_ratio * max(best FRE, FRE_noise)
//     -> AMBIGUOUS: no pose, no marker assignment, both FREs in the message. FRE_noise is the
//     ambiguity_noise_z quantile (99 %) of the FRE that noise alone gives with the points'
//     covariances (rigid_fit.hpp noiseFreQuantile): two fits that noise could tell apart only by
//     chance are never resolved by their FRE ratio;
//   * otherwise OK (all markers) or PARTIALLY_VISIBLE (one hidden).
// Several tools: greedy. The tool whose best free assignment is under its FRE limit, then uses the
// most markers, then has the lowest FRE / max_fre_mm, is decided first and claims its points and their hypothesis
// groups (an AMBIGUOUS tool claims the points of all its comparable assignments); then the next tool, among the points
// left. DEGRADED (fewer cameras than configured) is the caller's decision, from ToolResult::cameras_used.
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "trident/sdk/frames.hpp"
#include "trident/sdk/status.hpp"
#include "trident/sdk/tool.hpp"
#include "trident/sdk/tracker.hpp"
#include "trident/tool_identification/rigid_fit.hpp"

namespace trident::tool_identification {

struct MeasuredPoint {
    int index = -1;                                                     // caller's id, reported in MarkerMatch
    Eigen::Vector3d position = Eigen::Vector3d::Zero();                 // tracker (world) frame, mm
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity() * 0.0025;  // mm^2
    std::vector<std::string> cameras;                                   // the cameras that saw it
    // >= 0: alternative hypotheses (e.g. ambiguous binocular matches of one blob); at most one
    // point of a group is used, by all tools together. -1: no group.
    int hypothesis_group = -1;
    // Points that share any key exclude each other (e.g. a key per image detection: two pair
    // hypotheses built on the same blob cannot both be real, while hypotheses on different blobs can).
    std::vector<int> exclusive_keys;
};

struct IdentificationOptions {
    double tolerance_sigmas = 4.0;     // k in tol_ij
    double min_tolerance_mm = 0.25;    // floor of tol_ij (model manufacturing error, unmodelled noise)
    double max_tolerance_mm = 2.0;     // cap of tol_ij (a point with a huge covariance)
    double ambiguity_ratio = 1.5;      // comparable fits: FRE within this factor
    double ambiguity_noise_z = 2.326;  // FRE_noise quantile (one-sided normal z; 2.326 = 99 %)
    bool allow_partial = true;         // tools with >= 4 markers may be identified with one hidden
    // Above this many points, every marker must be seen: three points matching three distances by
    // chance become likely in a crowd of reflections (uniform random points in the working volume,
    // sigma 0.05 mm: a false 3-of-4 reference about once in 150 frames at 200 points, 0 in 300 at 100).
    std::size_t max_points_partial = 100;
    double hidden_marker_probe_mm = 3.0;  // 0 disables the probe
    Weighting weighting = Weighting::INVERSE_TRACE;
    // More points: nothing is identified (every tool MISSING, with the reason). In a crowd, three
    // random points match a 3-marker tool's distances by chance: measured with uniform random
    // points in the working volume (sigma 0.05 mm), a false handpiece in 0 of 300 frames at 300
    // points, ~0.3 % at 400, ~1.7 % at 600, ~4 % at 1000.
    std::size_t max_points = 300;
    std::size_t max_search_steps = 5'000'000;  // point tests per tool
    std::size_t max_candidates = 512;          // complete assignments per tool
};

struct MarkerMatch {
    int point_index = -1;                                // MeasuredPoint::index, -1 when hidden / unassigned
    Eigen::Vector3d fitted = Eigen::Vector3d::Zero();    // the model marker under the pose (tracker), when posed
    Eigen::Vector3d residual = Eigen::Vector3d::Zero();  // measured - fitted, zero when unmatched
    double residual_mm = 0.0;
};

struct ToolResult {
    std::string name;
    ToolStatus status = ToolStatus::MISSING;
    std::optional<RigidTransform> pose;  // tool name -> "tracker"; present for OK, PARTIALLY_VISIBLE, BAD_FIT
    double fre_mm = 0.0;                 // FRE of the pose; for AMBIGUOUS, of the best comparable assignment
    int markers_used = 0;
    std::vector<MarkerMatch> markers;       // one per model marker
    std::vector<std::string> cameras_used;  // sorted union of the used points' cameras
    std::string message;                    // why, in words
    RigidFit fit;                           // the fit behind `pose` (pose covariance); invalid without pose
    std::size_t candidates = 0;             // complete assignments found within tolerance
    bool search_truncated = false;          // a search bound was hit

    std::vector<int> pointIndices() const;  // MarkerMatch::point_index per marker
};

struct IdentificationResult {
    std::vector<ToolResult> tools;    // in the order of the definitions
    std::vector<int> unused_points;   // indices of the (finite) points no tool claimed
    std::size_t points_rejected = 0;  // non-finite position or covariance, ignored
    std::string message;              // frame-level notes, e.g. the point cap
};

IdentificationResult identifyTools(const std::vector<ToolDefinition>& tools, const std::vector<MeasuredPoint>& points,
                                   const IdentificationOptions& options = {});

// SDK view of a result (fre_mm set when a pose is present).
ToolPose toToolPose(const ToolResult& result);

// tool.tip under the pose, in pose.to(); nullopt when the tool has no tip.
std::optional<FramedPoint> tipPosition(const ToolDefinition& tool, const RigidTransform& pose);
// tool.axis (normalised) under the pose; nullopt when the tool has no axis.
std::optional<Eigen::Vector3d> axisDirection(const ToolDefinition& tool, const RigidTransform& pose);
// First-order covariance (mm^2, tracker frame) of the tip from the marker covariances through the
// fit; nullopt without a tip, a pose, or point covariances.
std::optional<Eigen::Matrix3d> tipCovariance(const ToolDefinition& tool, const ToolResult& result);
// Same for the axis direction (rad^2, rank 2).
std::optional<Eigen::Matrix3d> axisCovariance(const ToolDefinition& tool, const ToolResult& result);

}  // namespace trident::tool_identification
