#pragma once
// Deviation of a drilled (or navigated) implant axis from its plan, after the paper's section 3,
// Fig. 9c and Table 1 (Bi et al., Sensors 2022): entry deviation En, exit (apex) deviation Ex and
// angle deviation An, plus the depth and lateral components; PCA line fit of measured borehole
// points (Fig. 11); series statistics; the reference rows of the paper and its peers.
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace trident::deviation {

// All lengths in mm, angles in degrees; every point in one frame (the image frame).
struct Deviation {
    double entry_mm = 0.0;          // En: |actual entry - planned entry|
    double exit_mm = 0.0;           // Ex: |actual apex - planned apex|
    double angle_deg = 0.0;         // An: angle between the planned and actual axes (entry -> apex), [0, 180]
    double depth_mm = 0.0;          // (actual apex - planned apex) along the planned axis; + = deeper than planned
    double lateral_entry_mm = 0.0;  // entry offset perpendicular to the planned axis
    double lateral_exit_mm = 0.0;   // apex offset perpendicular to the planned axis
};

// Throws trident::ConfigError (empty `where`) for non-finite points or a planned or actual axis
// shorter than 1e-6 mm (its direction, hence the angle, is undefined).
Deviation computeDeviation(const Eigen::Vector3d& planned_entry, const Eigen::Vector3d& planned_apex,
                           const Eigen::Vector3d& actual_entry, const Eigen::Vector3d& actual_apex);

// Total least-squares line (PCA: the principal eigenvector of the scatter matrix, through the
// centroid). `direction` is unit and points from the first towards the last point of the input
// (projected on the line); `rms_mm` is the RMS perpendicular distance of the points to the line.
struct LineFit {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
    double rms_mm = 0.0;
    int points = 0;
};
// Throws trident::ConfigError (empty `where`) for fewer than 2 points, non-finite points, points
// that span less than 1e-6 mm, or points with no dominant direction (the spread across the line is
// at least kMaxCrossToAlongSpread of the spread along it).
inline constexpr double kMaxCrossToAlongSpread = 0.8;
LineFit fitLine(const std::vector<Eigen::Vector3d>& points);

// Actual entry/apex of a drilled hole from points measured on its axis or wall: the fitted axis,
// oriented like the plan (entry -> apex), clipped to the extent of the points along it.
std::pair<Eigen::Vector3d, Eigen::Vector3d> boreholeEndpoints(const std::vector<Eigen::Vector3d>& points,
                                                              const Eigen::Vector3d& planned_entry,
                                                              const Eigen::Vector3d& planned_apex);

// Series statistics. `std` is the sample standard deviation (n - 1; 0 for n = 1);
// `population_std` divides by n, which is what the paper's Table 1 "Std" row uses (docs/report.md).
// `max` is the worst value: the one with the largest magnitude, keeping its sign (signed for depth).
struct Stats {
    double mean = 0.0;
    double std = 0.0;
    double max = 0.0;
    int n = 0;
    double population_std = 0.0;
};
Stats stats(const std::vector<double>& values);  // n = 0 gives all zeros

struct SeriesSummary {
    Stats entry, exit, angle, depth;
    Stats lateral_entry, lateral_exit;
};
SeriesSummary summarize(const std::vector<Deviation>& deviations);

// Published figures to set ours beside (paper Table 1 and Table 2, BRIEF section 7). A NaN value
// is not published; `note` then says what is (e.g. a range).
struct ReferenceRow {
    std::string source;
    double entry_mean, entry_std, exit_mean, exit_std, angle_mean, angle_std;
    std::string note;
};
std::vector<ReferenceRow> referenceRows();

}  // namespace trident::deviation
