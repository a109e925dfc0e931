#pragma once
// Trinocular epipolar matching (paper section 2.1.2, eqs. 7-8) and triangulation of the matches.
//
// For a left detection P1 the epipolar line l21 = F_lm P1 (eq. 7) selects middle candidates P2;
// for each pair the right point is predicted from l31 = F_lr P1 and l32 = F_mr P2 (eq. 8): their
// intersection where the lines cross at a clear angle, otherwise (collinear optical centres make the
// two lines coincide) by point transfer (triangulate the pair, reproject into the right view). A
// right detection there, consistent with both lines, completes the triple; the triple is verified
// back in the middle image through F_mr. Detections left over are matched by camera pairs; a
// detection with several candidates on its epipolar line is not guessed: every candidate pair is
// kept as an alternative hypothesis of one group, for tool identification to resolve.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "trident/camera/rig.hpp"
#include "trident/triangulation/triangulate.hpp"

namespace trident::matching {

struct MatchSettings {
    double epipolar_tolerance_px = 1.5;   // point-line distance accepted, ideal pixels
    double transfer_tolerance_px = 2.0;   // distance to the predicted third-view point
    double min_line_angle_deg = 3.0;      // below this, eq. 8's intersection is replaced by transfer
    double max_pair_rms_px = 2.0;         // a triangulated pair with a larger reprojection RMS is dropped
    double max_view_residual_px = 0.5;    // a triple view off by more (e.g. two LEDs merged in it) is dropped
    double sigma_px = 0.05;               // centroid noise, for the covariance of each point
    bool binocular = true;                // match leftovers by camera pairs
    bool drop_shared_blob_views = true;   // the tracking pipeline applies dropSharedBlobViews
    std::size_t max_candidates = 2000;    // bound on candidate pairs per camera pair (drapes, sunlight)
};

struct MatchedPoint {
    std::vector<int> detection;  // per rig camera: index into that camera's detections, -1 if unused
    triangulation::TriangulatedPoint point;
    int group = -1;               // >= 0: alternative hypotheses of one ambiguity group
    int views() const;
};

struct MatchResult {
    std::vector<MatchedPoint> points;
    int trinocular = 0;          // points from three views
    int dropped_views = 0;       // triples that lost an outlying view (kept as two-view points)
    int binocular = 0;           // unique points from two views
    int ambiguous_groups = 0;    // groups of alternative pair hypotheses
    bool truncated = false;      // max_candidates was reached: some leftovers were not matched
    int shared_blob_views = 0;   // views dropped by dropSharedBlobViews
};

// `detections[c]` holds camera c's detected (distorted) centroids; an inactive camera has none.
// `active[c]` says whether camera c delivered a usable frame.
MatchResult matchAndTriangulate(const camera::CameraRig& rig, const std::vector<std::vector<Eigen::Vector2d>>& detections,
                                const std::vector<bool>& active, const MatchSettings& settings = {});

// Two LEDs whose discs join in one image give one blob there, centred between them; the point that
// used it is biased by up to half their distance while its residuals stay small (on the collinear rig
// most of the error lies along the epipolar line). The other LED is still triangulated from the
// cameras where it is seen on its own. So: a view c of point P whose blob (radius blob_radius[c][d]
// around detection d, e.g. the blob's semi-major axis) holds the projection of another unique point
// is dropped, and P is re-triangulated from its other views (removed when fewer than two remain or
// their fit is poor). Decided on the points as given, so the order of the points does not matter.
// Returns the number of views dropped (also added to result.shared_blob_views).
int dropSharedBlobViews(const camera::CameraRig& rig, const std::vector<std::vector<Eigen::Vector2d>>& detections,
                        const std::vector<std::vector<double>>& blob_radius, MatchResult& result,
                        const MatchSettings& settings = {});

// Binocular-only matching of two cameras (the baseline the trinocular matcher is measured against):
// each detection of `a` takes its nearest candidate on the epipolar line in `b`, without the third view.
MatchResult matchPairNearest(const camera::CameraRig& rig, const std::vector<std::vector<Eigen::Vector2d>>& detections,
                             std::size_t a, std::size_t b, const MatchSettings& settings = {});

}  // namespace trident::matching
