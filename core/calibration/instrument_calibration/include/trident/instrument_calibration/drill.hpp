#pragma once
// Drill calibration, paper section 2.3.3 (eqs. 19-23): the transform (R2, T2) from the drill
// model frame (the 3D model drawn by the navigation display) to the tool frame, from ball-drill
// endpoints known in both frames, by a rigid fit (Kabsch) of corresponding points.
//
// - Three ball drills: the short, the long and a bending drill (whose tip is off the axis). Their
//   endpoints in the model frame (from the design) and in the tool frame (pivot calibrations)
//   are fitted directly. The paper moves each world endpoint to the time t2 first (eq. 14 and
//   P'_t3 = R32 P_t3 + T32, misprinted as eq. 19); calibrateDrillFromMarkers does exactly that.
// - Two ball drills and an artificial third point (eqs. 21-23): v1 = p_mt2 - p_mt1 (model),
//   v2 = p_t2 - p'_t1 (tool), v3 = v1 x v2, and the third pair p_mt3 = p_mt1 + v3/|v3|,
//   p_t3 = p'_t1 + v3/|v3|. The roll about the drill axis is not observable from two points on
//   it; this choice gives the smallest rotation taking v1 onto v2, so the axis and the endpoints
//   are recovered and the roll is that of the minimal rotation. When v1 and v2 are parallel
//   (v3 = 0) a unit vector perpendicular to v1 is used instead (the rotation keeps it fixed).
//
// Refusals (CalibrationRefused): non-finite input, coincident endpoints, collinear three-ball
// endpoints, a failing rigid fit.
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "trident/instrument_calibration/axis.hpp"

namespace trident::instrument_calibration {

struct DrillCalibration {
    Eigen::Isometry3d drill_model_to_tool = Eigen::Isometry3d::Identity();  // (R2, T2): x_tool = R2 x_model + T2
    std::vector<Eigen::Vector3d> model_points;  // the corresponding pairs fitted (3), incl. the artificial one
    std::vector<Eigen::Vector3d> tool_points;
    double fre_mm = 0.0;                 // RMS residual of the fit
    std::vector<double> residuals_mm;    // per pair
    bool artificial_third_point = false;
};

// model_tips / tool_tips: short, long, bending drill endpoints.
DrillCalibration calibrateDrillThreeBalls(const std::array<Eigen::Vector3d, 3>& model_tips,
                                          const std::array<Eigen::Vector3d, 3>& tool_tips);

// Short and long drill endpoints; eqs. 21-23.
DrillCalibration calibrateDrillTwoBalls(const Eigen::Vector3d& model_short, const Eigen::Vector3d& model_long,
                                        const Eigen::Vector3d& tool_short, const Eigen::Vector3d& tool_long);
// The same from an axis calibration (its short and long tips).
DrillCalibration calibrateDrillTwoBalls(const Eigen::Vector3d& model_short, const Eigen::Vector3d& model_long,
                                        const AxisCalibration& axis);

// The paper's world-frame formulation: snapshots at t1 (short), t2 (long), t3 (bending); the
// endpoints at t1 and t3 are moved to t2 by rigid fits of the markers (eq. 14), then fitted. The
// result maps the drill model to the world frame at t2.
DrillCalibration calibrateDrillFromMarkers(const std::array<Eigen::Vector3d, 3>& model_tips,
                                           const std::array<MarkerSnapshot, 3>& snapshots);

// Eq. 20: a drill model point in the world frame, R_tg (R2 p + T2) + T_tg.
Eigen::Vector3d drillModelPointInWorld(const DrillCalibration& drill, const Eigen::Vector3d& model_point,
                                       const Eigen::Isometry3d& tool_to_world);

}  // namespace trident::instrument_calibration
