#pragma once
// Paired-point rigid registration (paper §2.4, §3 step 5): fiducials in the image (fixed) and the
// same fiducials measured with the calibrated tip relative to the reference template (moving).
// It never returns a fit it would not trust: every way out is either a result within the policy or
// a RegistrationRefused that says why.
//
// In the order it runs:
// 1. Input checks: finite coordinates, at least 3 points in each set, options in range.
// 2. Pairing.
//    - Order-free (default): findCorrespondence below pairs the sets by their rigid-invariant
//      mutual distances within a gate of max(1 mm, 6 FLE). The sets may differ in size: tracker
//      points that match no fiducial are extras (a rest, an extra touch) and are named; a fiducial
//      that no tracker point matches is missing, or an outlier when the nearest unpaired tracker
//      point lies within kOutlierSearchMm of where the pairs place it (it is named with that
//      distance). Neither takes part in the fit. A nearly symmetric layout that two pairings fit
//      alike is refused (AMBIGUOUS), and so is a pairing of only 3 fiducials (any triangle can
//      match another by chance: a fourth must confirm it; NO_CORRESPONDENCE).
//    - Ordered (`ordered`): moving[i] is fixed[i]'s partner; the sets must be of equal size.
// 3. Outliers among the pairs, one at a time: each used fiducial i is predicted by the fit of the
//    others (leave-one-out); its residual e_i is compared with what noise explains,
//    s_i = sqrt(FLE^2 + TRE_{-i}(f_i)^2) (Fitzpatrick's TRE of the others at f_i). Of the fiducials
//    with e_i / s_i above outlier_factor, the one whose removal leaves the lowest RMS FRE of the
//    others is excluded and the fit redone (a good fiducial that an outlier pulls away has a large
//    ratio too; removing the outlier is what makes the rest agree), while at least
//    max(3, min_fiducials) well-spread fiducials remain; when excluding it would leave fewer, the
//    registration is refused (OUTLIER) naming the fiducial to re-touch. Needs 4 used fiducials.
// 4. The fit: Eigen::umeyama without scaling (Arun / Horn / Umeyama least squares, det R = +1) over
//    the used fiducials; FRE_i = |T m_i - f_i|, fre_rms_mm = sqrt(mean FRE_i^2) over them.
//    Image fiducials closer together than the gate are refused (a duplicate: the pairing would be
//    arbitrary).
// 5. Conditioning: fewer than max(3, min_fiducials) used, or used fiducials collinear (RMS distance
//    from their best line below min_line_spread_mm, in either set), is refused.
// 6. Policy: fre_rms_mm above max_fre_mm, or any used FRE_i above max_fiducial_error_mm, is refused
//    (POOR_FIT, a FitRefused carrying the fit and the fiducials to re-touch). In ordered mode the
//    message says when an order-free pairing would fit.
// 7. TRE (Fitzpatrick, West & Maurer 1998, eq. 46) from the used fiducials only:
//      TRE^2(r) = FLE^2 / N * (1 + 1/3 sum_k d_k^2 / f_k^2),
//    d_k the distance of r from principal axis k of the fiducials (through their centroid), f_k the
//    RMS distance of the fiducials from that axis. FLE is the RMS 3D localisation error of one
//    fiducial pair: with errors on both sides, sqrt(FLE_image^2 + FLE_tracker^2).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "trident/registration/refusal.hpp"
#include "trident/sdk/frames.hpp"
#include "trident/sdk/registration.hpp"

namespace trident::registration {

// How far (mm, under the fit of the pairs) an unpaired tracker point may lie from a fiducial for the
// fiducial to be named an outlier rather than missing.
inline constexpr double kOutlierSearchMm = 10.0;

// Site key registration.max_verification_error_mm: a verification landmark farther than this from
// where the registration puts it raises an alarm.
inline constexpr double kDefaultMaxVerificationErrorMm = RegistrationLimits{}.max_verification_error_mm;

struct PairedOptions {
    double fle_mm = 0.25;          // RMS fiducial localisation error of a pair (both sides), mm
    double outlier_factor = 3.0;   // exclude a fiducial whose e_i / s_i exceeds this
    bool ordered = false;          // moving[i] is the partner of fixed[i]
    double min_line_spread_mm = 1.0;  // collinearity limit (RMS distance from the best line)
    int min_fiducials = 3;            // fewest fiducials a fit may use (at least 3)
    // Policy (site keys registration.max_fre_mm, registration.max_fiducial_error_mm).
    double max_fre_mm = RegistrationLimits{}.max_fre_mm;                        // RMS FRE of the used fiducials
    double max_fiducial_error_mm = RegistrationLimits{}.max_fiducial_error_mm;  // FRE of any one used fiducial
};

// A fiducial left out of the fit: an outlier (with the tracker point it was paired with, and how far
// that point lies from where the used fiducials place it) or missing (no tracker point near it).
struct ExcludedFiducial {
    int fixed_index = -1;
    int moving_index = -1;   // -1: missing
    double error_mm = 0.0;   // distance under the final fit (outliers)
    double ratio = 0.0;      // error / expected error (leave-one-out outliers), 0 otherwise
    std::string reason;      // a complete sentence
};

// The fit over every paired fiducial, outliers included: what the registration would have been.
struct FitBeforeExclusion {
    trident::RigidTransform moving_to_fixed;
    double fre_rms_mm = 0.0;
    int fiducials = 0;
    double translation_change_mm = 0.0;  // at the fiducials' centroid, against the final fit
    double rotation_change_deg = 0.0;
};

struct PairedResult {
    trident::RigidTransform moving_to_fixed;
    std::vector<int> used;            // fixed indices in the fit, ascending
    std::vector<double> fre_mm;       // per fixed fiducial; NaN where not used
    double fre_rms_mm = 0.0;          // over the used fiducials
    double max_fre_mm = 0.0;          // the largest used FRE_i
    std::vector<int> correspondence;  // moving index per fixed fiducial, -1 where not used
    std::vector<ExcludedFiducial> outliers;  // in the order they were excluded
    std::vector<int> missing;                // fixed indices without a tracker point
    std::vector<int> extra_moving;           // moving indices paired with no fiducial
    std::optional<FitBeforeExclusion> before_exclusion;  // set when outliers were excluded
    std::vector<double> predicted_tre_mm;    // per target, from the used fiducials
    std::vector<std::string> warnings;
};

// A fit beyond the policy: the figures, and the fiducials whose re-touch the user is offered.
class FitRefused : public RegistrationRefused {
public:
    FitRefused(RefusalReason reason, const std::string& message, PairedResult fit, std::vector<int> retouch)
        : RegistrationRefused(reason, message), fit_(std::move(fit)), retouch_(std::move(retouch)) {}
    const PairedResult& fit() const noexcept { return fit_; }
    const std::vector<int>& retouch() const noexcept { return retouch_; }  // fixed indices

private:
    PairedResult fit_;
    std::vector<int> retouch_;
};

// `targets` are in the fixed frame.
PairedResult registerPoints(const std::vector<Eigen::Vector3d>& fixed, const std::vector<Eigen::Vector3d>& moving,
                            const std::vector<Eigen::Vector3d>& targets, const PairedOptions& options,
                            const std::string& fixed_frame = "image", const std::string& moving_frame = "reference");

// Fitzpatrick's TRE at `target` (same frame as the fiducials). Refuses < 3 or collinear fiducials.
double predictTre(const std::vector<Eigen::Vector3d>& fiducials, const Eigen::Vector3d& target, double fle_mm);

// Tracker side: a tip position in the world (camera) frame -> reference template frame,
// reference_to_world^-1 * tip. Collecting fiducials this way makes head motion irrelevant.
Eigen::Vector3d toReference(const trident::RigidTransform& reference_to_world, const Eigen::Vector3d& tip_world);

// Verification after registration: a landmark that was not used (a bead, a cusp) located in the
// image and touched with the tracker. distance_mm = |T tracker - image|; alarm above limit_mm.
struct LandmarkCheck {
    Eigen::Vector3d image_mm = Eigen::Vector3d::Zero();
    Eigen::Vector3d mapped_mm = Eigen::Vector3d::Zero();  // the touched point in the image frame
    double distance_mm = 0.0;
    double limit_mm = 0.0;
    bool alarm = false;
};
// Refuses non-finite points, a non-positive limit, and a tracker point in another frame than the
// registration's source (the caller passes `tracker_frame`).
LandmarkCheck checkLandmark(const trident::RigidTransform& moving_to_fixed, const Eigen::Vector3d& image_mm,
                            const Eigen::Vector3d& tracker_mm, double limit_mm,
                            const std::string& tracker_frame = "reference");

// Rigid-invariant point pairing, used by the correspondence search and by orderBeads.
// Hypotheses come from triplets: a few well-spread fixed triplets, each against every moving
// triplet whose pairwise distances agree within gate_mm; each hypothesis' transform assigns every
// fixed point its nearest unused moving point within gate_mm (globally closest pairs first), is
// refitted on the pairs and reassigned once. The best assignment has the most pairs, then the
// lowest RMS. `ambiguous` is set when a different assignment with as many pairs, whose transform
// places some fixed point more than gate_mm elsewhere (a symmetric layout, not a repeated moving
// point), has an RMS below max(2 * best, ambiguity_mm).
struct Correspondence {
    std::vector<int> moving_index;  // per fixed point, -1 when unmatched
    int matched = 0;
    double rms_mm = 0.0;
    bool ambiguous = false;
    double second_rms_mm = -1.0;  // RMS of the best different assignment (-1: none)
};
Correspondence findCorrespondence(const std::vector<Eigen::Vector3d>& fixed,
                                  const std::vector<Eigen::Vector3d>& moving, double gate_mm, double ambiguity_mm);

}  // namespace trident::registration
