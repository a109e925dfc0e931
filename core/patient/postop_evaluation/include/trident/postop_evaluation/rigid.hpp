#pragma once
// Rigid registration of a post-operative CBCT to the pre-operative one (both trident::Volume, in
// their own LPS frames, with different voxel sizes, fields of view and patient positions).
//
// Method (ITK v4 registration framework)
// - Fixed image: the post-op volume; moving image: the pre-op volume cropped to a box around the
//   planned site (half-size = half the post-op field of view's largest extent + preop_margin_mm). The
//   ITK transform maps fixed to moving points, so it is directly postop_to_preop.
// - Transform: VersorRigid3DTransform about the post-op field-of-view centre.
// - Initialisation: CenteredTransformInitializer with MOMENTS on bone-weight images
//   (w = clamp(HU - 200, 0, 1000), metal-masked voxels 0), the pre-op one cropped to a box of the
//   post-op field of view's size around the planned site: the centres of bone mass are aligned, the
//   rotation starts at identity. This assumes the post-op field of view is roughly centred on the
//   implant region, as a small-volume post-op scan is. RigidOptions::initial_postop_to_preop, when
//   set, replaces it.
// - Metric: MattesMutualInformationImageToImageMetricv4 (histogram_bins), random sampling of
//   sampling_fraction of the fixed voxels at full resolution, seeded; coarser levels take
//   sampling_fraction x shrink^2 (at most all), so every level has about as many samples. Metal and its streaks are masked:
//   voxels at or above metal_hu, dilated by metal_margin_mm, are excluded in both images (the
//   implant and the drilled bed are what differs between the scans).
// - Optimiser: RegularStepGradientDescentOptimizerv4, scales from the physical shift of each
//   parameter, so the step is in mm at the field of view; the first step is learning_rate_mm at the
//   coarsest level and shrinks with the level's shrink factor (2, 1, 0.5 mm by default: a full-resolution
//   level that started with the coarse step could leave the coarse levels' basin), relaxation 0.5, down
//   to min_step_mm, at most max_iterations per level.
// - A jump at the last level (max_last_level_motion_mm) is run again from the coarse and from the fine
//   answer with other sampling seeds; the result stands only when both end within a third of that limit
//   and neither jumps (RigidQuality::restarts), else it is refused.
// - Multi-resolution: shrink factors and Gaussian smoothing sigmas (mm) per level, default 4/2/1
//   and 1.0/0.5/0.
//
// Quality numbers: the overlap (fraction of the unmasked post-op voxels that the transform maps
// inside the pre-op volume), the motion of the last level (the largest displacement of the post-op
// field of view's corners and centre between the start and the end of the last level, mm), the
// final metric value (Mattes: negative mutual information, lower is better), whether the last level
// converged (the step fell below min_step_mm, not the iteration limit).
//
// Refusals (EvaluationRefused, refusal.hpp), in the order checked: INVALID_INPUT (empty volume,
// bad option); SMALL_OVERLAP before registering (the initial transform) and after it
// (overlap < min_overlap); NOT_CONVERGED; LEVEL_JUMP (last level motion > max_last_level_motion_mm);
// POOR_METRIC (metric > max_metric). Every message gives the measured value and the limit.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "trident/sdk/frames.hpp"
#include "trident/sdk/volume.hpp"

namespace trident::postop_evaluation {

inline constexpr const char* kPostopFrame = "postop_image";  // the post-op scan's LPS frame

struct RigidOptions {
    double metal_hu = 2500.0;         // at or above: metal (masked from the metric)
    double metal_margin_mm = 2.0;     // dilation of the metal mask (streaks next to the metal)
    double preop_margin_mm = 10.0;    // pre-op crop beyond the post-op field of view's half-size
    int histogram_bins = 48;
    double sampling_fraction = 0.08;  // random samples per level, fraction of the fixed voxels (0, 1]
    std::uint32_t seed = 1;
    std::vector<int> shrink_factors = {4, 2, 1};
    std::vector<double> smoothing_sigmas_mm = {1.0, 0.5, 0.0};
    double learning_rate_mm = 2.0;
    double min_step_mm = 0.005;
    int max_iterations = 200;         // per level
    // Limits (refusals).
    double min_overlap = 0.5;
    // The same jaw registers at -0.74 .. -0.77 (0.4 mm post-op voxels, 30 HU noise, streaks); another
    // patient's (the anatomy 1.25x) at -0.47.
    double max_metric = -0.6;
    double max_last_level_motion_mm = 1.5;
    // Replaces the moments initialisation (frames "postop_image" -> "image").
    std::optional<RigidTransform> initial_postop_to_preop;
};

struct RigidQuality {
    double initial_overlap = 0.0;
    double overlap = 0.0;
    double last_level_motion_mm = 0.0;
    bool converged = false;
    std::string stop_condition;           // the optimiser's own words for the last level
    std::vector<double> level_metrics;    // final metric of each level
    std::vector<int> level_iterations;
    // After a jump at the last level, the registration is run again from the coarse levels' result and from
    // the jumped one (another sampling seed); it is kept only when both runs agree and neither jumps.
    int restarts = 0;
    double restart_disagreement_mm = 0.0;  // largest distance at the field of view's corners between the two
};

struct RigidResult {
    RigidTransform postop_to_preop{kPostopFrame, frames::kImage};
    double metric = 0.0;    // final Mattes value (negative MI; lower is better)
    int iterations = 0;     // over all levels
    RigidQuality quality;
};

// `preop_site_mm` (pre-op frame) is where the implant was planned: the crop and the initialisation
// are centred there. Throws EvaluationRefused.
RigidResult registerRigid(const Volume& preop, const Volume& postop, const Eigen::Vector3d& preop_site_mm,
                          const RigidOptions& options = {});

}  // namespace trident::postop_evaluation
