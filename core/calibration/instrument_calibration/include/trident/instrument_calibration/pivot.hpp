#pragma once
// Endpoint (pivot) calibration, paper section 2.3.1: the tool is rotated about its ball tip held
// in a pit; the result is the tip in the tool frame and the pit in the world frame.
//
// Methods
// - SPHERE (eqs. 9-12): every marker stays at a fixed distance R_i from the pit P,
//   |P_ij - P| = R_i. Subtracting each marker's first-sample equation removes R_i:
//   2 (P_ij - P_i1)^T P = |P_ij|^2 - |P_i1|^2, stacked as G P = D and solved in the least-squares
//   sense (P = (G^T G)^-1 G^T D, computed with a column-pivoting QR). For marker-position input
//   the markers are the measured ones; for pose input they are the tool-frame points
//   PivotOptions::sphere_points mapped by each pose. The tip in the tool frame is then the
//   least-squares p_tip = mean_i R_i^T (P - t_i) (eq. 13 inverted).
//   Subtracting the first sample (SphereReference::FIRST_SAMPLE, eq. 10 as printed, the default)
//   puts that one sample's noise into every row: the error then does not fall with the number of
//   samples (see the tests). SphereReference::MEAN subtracts each marker's mean equation instead,
//   2 (P_ij - mean_j P_ij)^T P = |P_ij|^2 - mean_j |P_ij|^2, which also removes R_i and averages
//   the noise down; on noise-free input both give the exact centre.
// - ALGEBRAIC: one linear least-squares step on [R_i | -I] [p_tip; p_pivot] = -t_i for all poses,
//   solved by SVD.
// - ROBUST: ALGEBRAIC with outlier removal. A least-median-of-squares start (random subsets of 4
//   poses, seeded; the hypothesis with the smallest median squared residual wins) gives a robust
//   scale; then iterative 3-sigma rejection: fit on the inliers, residual distance d_i of every
//   pose, sigma = RMS of d over the current inliers, inliers = {d_i <= k sigma}, until the set stops
//   changing. Every pose may come back in. samples_rejected says how many were removed.
//
// Residuals: r_i = R_i p_tip + t_i - p_pivot (world, mm), the distance of sample i's tip from the
// pivot; rms_mm = sqrt(mean |r_i|^2) and rms_component_mm the per-axis RMS, over the used samples.
//
// Refusals are CalibrationRefused (refusal.hpp), checked in this order: non-finite input
// (NON_FINITE_INPUT) or a non-rigid pose (INVALID_INPUT); fewer samples than needed
// (TOO_FEW_SAMPLES, the message says how many are needed); rotation spread below the minimum
// (SMALL_ROTATION_SPREAD, message with the measured spread and the minimum); a rank-deficient
// system (RANK_DEFICIENT, e.g. every rotation about one axis, or identical rotations when the
// spread check is disabled).
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trident/instrument_calibration/rotation_spread.hpp"

namespace trident::instrument_calibration {

enum class PivotMethod { SPHERE, ALGEBRAIC, ROBUST };

// Which equation SPHERE subtracts to eliminate the radii R_i (see above).
enum class SphereReference { FIRST_SAMPLE, MEAN };

std::string_view toString(PivotMethod method);               // "sphere", "algebraic", "robust"
std::optional<PivotMethod> parsePivotMethod(std::string_view name);

// The fewest samples (poses or marker frames) a method accepts: SPHERE 4, ALGEBRAIC 3, ROBUST 8.
std::size_t minimumSamples(PivotMethod method);

struct RobustOptions {
    double rejection_sigma = 3.0;  // k: reject d_i > k * RMS(d over inliers)
    int max_iterations = 50;       // of the rejection loop
    int hypotheses = 500;          // least-median-of-squares subsets; 0 starts from the full fit
    double min_threshold_mm = 1e-3;  // the rejection threshold never goes below this (noise-free input)
    std::uint64_t seed = 1;        // for the subsets: the result is deterministic
};

struct PivotOptions {
    PivotMethod method = PivotMethod::ALGEBRAIC;
    double min_rotation_spread_deg = 10.0;  // RotationSpread::max_deg below this is refused; 0 disables
    std::size_t min_samples = 0;            // raises minimumSamples(method); never lowers it
    // Relative singular value (smallest / largest) below which the system counts as rank-deficient.
    double rank_tolerance = 1e-6;
    // A warning (not a refusal) when the second principal rotation spread is below this (deg).
    double warn_second_axis_spread_deg = 2.0;
    // Pose input to SPHERE: tool-frame points whose world positions play the markers. The default
    // is the pose origin and three points 100 mm along the tool axes.
    std::vector<Eigen::Vector3d> sphere_points = {Eigen::Vector3d::Zero(), Eigen::Vector3d(100, 0, 0),
                                                  Eigen::Vector3d(0, 100, 0), Eigen::Vector3d(0, 0, 100)};
    SphereReference sphere_reference = SphereReference::FIRST_SAMPLE;
    RobustOptions robust;
    // A non-rigid input pose (max |R^T R - I| above this) is refused.
    double max_orthonormality_error = 1e-3;
};

struct PivotSampleResidual {
    std::size_t index = 0;                                  // input order
    Eigen::Vector3d residual_mm = Eigen::Vector3d::Zero();  // R_i p_tip + t_i - p_pivot (world)
    double distance_mm = 0.0;                               // |residual|
    bool used = true;                                       // false: rejected by ROBUST
};

struct PivotResult {
    PivotMethod method = PivotMethod::ALGEBRAIC;
    Eigen::Vector3d tip_offset_mm = Eigen::Vector3d::Zero();   // tool frame
    Eigen::Vector3d pivot_point_mm = Eigen::Vector3d::Zero();  // world (tracker) frame
    double rms_mm = 0.0;                                       // over the used samples
    Eigen::Vector3d rms_component_mm = Eigen::Vector3d::Zero();
    double max_residual_mm = 0.0;  // over the used samples
    std::size_t samples_used = 0;
    std::size_t samples_rejected = 0;
    std::vector<std::size_t> rejected;           // input indices of the rejected samples
    std::vector<PivotSampleResidual> residuals;  // every input sample, in input order
    RotationSpread rotation_spread;              // of the used samples
    // Condition number (largest / smallest singular value) of the solved linear system:
    // [R_i | -I] for ALGEBRAIC and ROBUST, G (eq. 11) for SPHERE.
    double condition_number = 0.0;
    int iterations = 0;                  // ROBUST: rejection iterations run
    double rejection_threshold_mm = 0.0;  // ROBUST: final k * sigma
    std::vector<std::string> warnings;   // e.g. rotation mostly about one axis
};

// Pose input (tool -> world, mm). SPHERE uses options.sphere_points.
PivotResult calibratePivot(const std::vector<Eigen::Isometry3d>& poses, const PivotOptions& options = {});

// Marker-position input: frames[j][i] is marker i at time j (world, mm), the same markers in the
// same order in every frame, at least 3 of them, not collinear. Each frame's pose is the rigid fit
// of `model` (tool-frame marker positions) onto the frame; an empty model takes the first frame's
// markers, so the tool frame is then the world frame at the first sample (the paper's "stored"
// marker coordinates, eq. 13). SPHERE solves eqs. 9-12 on the measured markers themselves;
// ALGEBRAIC and ROBUST run on the fitted poses. Residuals use the fitted poses.
PivotResult calibratePivotFromMarkers(const std::vector<std::vector<Eigen::Vector3d>>& frames,
                                      const PivotOptions& options = {},
                                      const std::vector<Eigen::Vector3d>& model = {});

// Eqs. 10-12 alone: the least-squares centre of the spheres the markers move on. Refuses (as
// above) non-finite input, fewer than 2 frames, differing marker counts, and rank deficiency of G.
Eigen::Vector3d sphereCentre(const std::vector<std::vector<Eigen::Vector3d>>& frames, double rank_tolerance = 1e-6,
                             SphereReference reference = SphereReference::FIRST_SAMPLE);

}  // namespace trident::instrument_calibration
