#pragma once
// Paired-point rigid registration (paper §2.4, §3 step 5): fiducials in the image (fixed) and the
// same fiducials measured with the calibrated tip relative to the reference template (moving).
//
// - Solver: Eigen::umeyama without scaling (Arun / Horn / Umeyama least squares, det R = +1).
// - FRE_i = |T m_i - f_i|, fre_rms_mm = sqrt(mean FRE_i^2).
// - Outlier: each fiducial i is predicted by the fit of the others (leave-one-out); its residual
//   e_i is compared with what noise explains, s_i = sqrt(FLE^2 + TRE_{-i}(f_i)^2) (Fitzpatrick's
//   TRE of the other N-1 fiducials at f_i). The worst e_i / s_i above outlier_factor is flagged
//   (outlier, outlier_reason, a warning); it is not removed. Needs N >= 4.
// - TRE (Fitzpatrick, West & Maurer 1998, eq. 46):
//     TRE^2(r) = FLE^2 / N * (1 + 1/3 sum_k d_k^2 / f_k^2),
//   d_k the distance of r from principal axis k of the fiducials (through their centroid), f_k the
//   RMS distance of the fiducials from that axis. FLE is the RMS 3D localisation error of one
//   fiducial pair: with errors on both sides, sqrt(FLE_image^2 + FLE_tracker^2).
// - Refusals (RegistrationRefused): fewer than 3 fiducials, different counts, NaN/inf, collinear
//   fiducials (RMS distance from their best line below min_line_spread_mm, in either set), fle_mm
//   not positive, and for the correspondence search no consistent or an ambiguous pairing.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "trident/sdk/frames.hpp"

namespace trident::registration {

struct PairedOptions {
    double fle_mm = 0.25;          // RMS fiducial localisation error of a pair (both sides), mm
    double outlier_factor = 3.0;   // flag e_i / s_i above this
    bool find_correspondence = false;  // the order of `moving` is unknown
    double min_line_spread_mm = 1.0;   // collinearity limit (RMS distance from the best line)
};

struct PairedResult {
    trident::RigidTransform moving_to_fixed;
    std::vector<double> fre_mm;  // per fixed fiducial
    double fre_rms_mm = 0.0;
    std::vector<int> correspondence;  // moving index for each fixed point
    int outlier = -1;                 // fixed index of the flagged fiducial, -1 if none
    std::string outlier_reason;
    std::vector<double> predicted_tre_mm;  // per target
    std::vector<std::string> warnings;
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

// Rigid-invariant point pairing, used by the correspondence search and by orderBeads.
// Hypotheses come from triplets: a few well-spread fixed triplets, each against every moving
// triplet whose pairwise distances agree within gate_mm; each hypothesis' transform assigns every
// fixed point its nearest unused moving point within gate_mm (globally closest pairs first), is
// refitted on the pairs and reassigned once. The best assignment has the most pairs, then the
// lowest RMS. `ambiguous` is set when a different assignment with as many pairs has an RMS below
// max(2 * best, ambiguity_mm).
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
