#pragma once
// Marker-free trace registration: the surgeon traces the occlusal and buccal surfaces of at least
// three teeth with the calibrated pointer (hundreds of tip positions in the reference template's
// frame); a robust point-to-plane ICP maps them onto the enamel surface extracted from the CBCT
// (enamel_surface.hpp), starting from a coarse paired-point fit of a few landmarks (cusp tips).
// It never returns a fit it would not trust: the result is within the limits, or a TraceRefused
// says why.
//
// In the order it runs:
// 1. Input checks: finite coordinates (NON_FINITE_INPUT); options in range (INVALID_INPUT); trace
//    points within duplicate_mm of an earlier one are dropped, and more than
//    max_duplicate_fraction of them is refused (DUPLICATE_POINTS: a frozen tracker stream); fewer
//    than min_points remaining (TOO_FEW_POINTS); fewer than 3 landmark pairs or lists of different
//    sizes (TOO_FEW_LANDMARKS); two landmarks closer than 1 mm (DUPLICATE_POINTS); landmarks whose
//    RMS distance from their best line is below min_landmark_spread_mm, in either frame
//    (COLLINEAR_LANDMARKS).
// 2. Coarse start: Eigen::umeyama (no scaling) of the tracker landmarks onto the image landmarks.
// 3. Trace normals: the normal of each trace point is the smallest principal axis of its
//    normal_neighbours nearest trace points (within 3 mm); it is known when that neighbourhood is
//    planar (smallest eigenvalue below a quarter of the middle one), and its sign is not.
// 4. Robust point-to-plane ICP. Each iteration maps the points y_i = T p_i, finds the closest
//    surface point q_i with its outward normal n_i, and the residual
//        r_i = n_i . (y_i - q_i) - tip_radius_mm.
//    A point is a candidate when |y_i - q_i| <= gate and its trace normal (when known) lies within
//    max_normal_angle_deg of +-n_i; of the candidates, the trim_fraction * N with the smallest
//    |r_i| are used (trimmed ICP). One Gauss-Newton step on the linearised residual,
//        r_i(x) = r_i + J_i x,  J_i = [ ((y_i - c) x n_i)^T / L , n_i^T ],  x = [L w ; dt],
//    (c the used points' centroid, L their RMS distance from it, w a small rotation about c, so
//    both halves of x are in mm), solves (J^T J) x = -J^T r in the eigenbasis of J^T J over the
//    eigenvalues above 1e-4 of the largest (no motion along a direction the trace does not
//    constrain, where noise would make it drift) and updates
//    T <- Trans(c + dt) Rot(w) Trans(-c) T. The gate is coarse_gate_mm until the step falls below
//    convergence_mm (at distance L), then gate_mm until it falls below it again: converged. More
//    than max_iterations in all is NOT_CONVERGED.
// 5. The fit's figures at the final T: surface_rms_mm = sqrt(mean r_i^2) over the used points;
//    conditioning = the eigenvalues of J^T J (6x6, ascending) and their ratio smallest / largest;
//    the covariance of x, sigma^2 (J^T J)^-1 with sigma^2 = sum r_i^2 / (N_used - 6); at a target t
//    (image frame) the displacement is J_t x with J_t = [ -[t - c]_x / L , I ], and
//        predicted_tre_mm(t) = sqrt(trace(J_t Cov J_t^T))   (3D RMS).
//    This is the error the tracing noise explains; a systematic error of the surface (voxel size,
//    segmentation) adds to it and is not in it.
// 6. Limits, in this order: more than max_rejected_fraction of the (deduplicated) points not used
//    (TOO_MANY_REJECTED); surface_rms_mm above max_surface_rms_mm (POOR_FIT); fewer than min_teeth
//    teeth with at least min_points_per_tooth used points each (TOO_FEW_TEETH); a conditioning
//    ratio below min_conditioning (DEGENERATE: the message names each unconstrained direction, a
//    translation along an axis or a rotation about an axis through a point); a landmark that the
//    fit puts farther than max_landmark_error_mm from its image point (LANDMARK_MISMATCH: the
//    surface fit and the landmarks disagree, e.g. the trace slid to a neighbouring tooth). The
//    trace's own sufficiency comes before the landmarks: an undetermined fit may drift, and the
//    landmarks' disagreement would then hide the reason.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "trident/sdk/frames.hpp"
#include "trident/surface_registration/enamel_surface.hpp"
#include "trident/surface_registration/refusal.hpp"

namespace trident::surface_registration {

struct TraceOptions {
    double trim_fraction = 0.9;          // of all points, the closest candidates used (0.5 .. 1)
    double coarse_gate_mm = 5.0;         // candidate gate until the first convergence
    double gate_mm = 2.0;                // candidate gate after it
    double max_normal_angle_deg = 60.0;  // between a trace normal and the surface normal
    int normal_neighbours = 12;          // for the trace normals (0: no normal check)
    double tip_radius_mm = 0.0;          // the traced points lie this far outside the surface (ball tip)
    int max_iterations = 100;
    double convergence_mm = 1e-4;        // step (at the points' RMS radius) counted as converged
    int min_points = 100;                // trace points, after dropping duplicates
    double duplicate_mm = 1e-3;          // a trace point this close to an earlier one is a duplicate
    double max_duplicate_fraction = 0.1;
    double min_landmark_spread_mm = 1.0;  // collinearity limit (RMS distance from the best line)
    double max_landmark_error_mm = 3.0;   // landmark against the final fit
    int min_teeth = 3;
    int min_points_per_tooth = 10;        // used points for a tooth to count as traced
    double min_conditioning = 4e-3;       // smallest / largest eigenvalue of J^T J
    double max_surface_rms_mm = 0.3;
    double max_rejected_fraction = 0.3;
};

struct TraceConditioning {
    Eigen::Matrix<double, 6, 1> eigenvalues = Eigen::Matrix<double, 6, 1>::Zero();  // of J^T J, ascending, mm^2
    double ratio = 0.0;                     // smallest / largest
    std::vector<std::string> weak_directions;  // below min_conditioning, as sentences
};

struct ToothUse {
    int component = 0;  // ToothComponent::index
    int points = 0;     // used points on it
};

struct TargetPrediction {
    Eigen::Vector3d point_mm = Eigen::Vector3d::Zero();  // image frame
    double predicted_tre_mm = 0.0;                       // 3D RMS
};

// The figures of a fit, accepted or refused.
struct TraceFit {
    int points_total = 0;      // trace points given
    int points_duplicate = 0;  // dropped as duplicates
    int points_used = 0;
    int points_rejected = 0;   // deduplicated points not used (gate, normal, trimming)
    double surface_rms_mm = 0.0;
    int iterations = 0;
    bool converged = false;
    TraceConditioning conditioning;
    std::vector<ToothUse> teeth;   // components with used points, most used first
    int teeth_traced = 0;          // with at least min_points_per_tooth
    std::vector<double> landmark_error_mm;  // |T tracker_k - image_k| under the final fit
    std::vector<std::string> warnings;
};

struct TraceResult : TraceFit {
    trident::RigidTransform reference_to_image;  // "reference" -> "image"
    Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  // of x = [L w; dt], mm^2
    Eigen::Vector3d centre_mm = Eigen::Vector3d::Zero();  // c (image frame)
    double lever_mm = 1.0;                                // L
    std::vector<TargetPrediction> targets;
};

class TraceRefused : public ConfigError {
public:
    TraceRefused(TraceRefusalReason reason, const std::string& message, TraceFit fit = {})
        : ConfigError("", message), reason_(reason), fit_(std::move(fit)) {}
    TraceRefusalReason reason() const noexcept { return reason_; }
    const TraceFit& fit() const noexcept { return fit_; }  // empty for input refusals

private:
    TraceRefusalReason reason_;
    TraceFit fit_;
};

// Coarse landmarks: the same anatomical points (e.g. cusp tips) in the image and touched in the
// reference frame, paired by index.
struct TraceLandmarks {
    std::vector<Eigen::Vector3d> image_mm;
    std::vector<Eigen::Vector3d> tracker_mm;
};

// `trace_tracker`: pointer tip positions in the reference frame (mm); `targets`: image-frame points
// (e.g. the implant site) where the error is predicted. Throws TraceRefused.
TraceResult registerTrace(const EnamelSurface& surface, const std::vector<Eigen::Vector3d>& trace_tracker,
                          const TraceLandmarks& landmarks, const std::vector<Eigen::Vector3d>& targets = {},
                          const TraceOptions& options = {});

}  // namespace trident::surface_registration
