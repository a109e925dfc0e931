#pragma once
// Axis calibration, paper section 2.3.2 (eqs. 14-18): a short and a long ball drill (effective
// lengths l1 < l2) are each pivot-calibrated; the drill axis runs from the short drill's tip to
// the long drill's tip.
//
// With tool-frame tips (two PivotResult::tip_offset_mm) both tips are already in one frame, so
// v = p_long - p_short (eq. 16) directly. The paper's formulation works in the world frame: the
// marker positions P_01 at t1 and P_02 at t2 give (R12, T12) by a rigid fit (eq. 14, Kabsch),
// P'_t1 = R12 P_t1 + T12 (eq. 15) and v = P_t2 - P'_t1 (eq. 16), everything in the world frame at
// t2; that frame is the tool frame when the markers at t2 are the tool's stored marker positions.
//
// Refusals (CalibrationRefused): non-finite input, l2 <= l1 or l1 <= 0, tips less than 1e-3 mm
// apart, a rigid fit that fails (fewer than 3 or collinear markers, differing counts).
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace trident::instrument_calibration {

struct PivotResult;

struct AxisCalibration {
    Eigen::Vector3d short_tip_mm = Eigen::Vector3d::Zero();  // P'_t1, tool frame
    Eigen::Vector3d long_tip_mm = Eigen::Vector3d::Zero();   // P_t2, tool frame
    Eigen::Vector3d vector_mm = Eigen::Vector3d::Zero();     // v = P_t2 - P'_t1 (eq. 16)
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();         // v / |v|: unit, towards the tip
    double short_length_mm = 0.0;                            // l1
    double long_length_mm = 0.0;                             // l2
    double tip_distance_mm = 0.0;                            // |v|
    double length_mismatch_mm = 0.0;                         // |v| - (l2 - l1): 0 for consistent lengths
    std::vector<std::string> warnings;                       // |length_mismatch_mm| > max_length_mismatch_mm
};

// From the two tips in the tool frame.
AxisCalibration calibrateAxis(const Eigen::Vector3d& short_tip_mm, double l1, const Eigen::Vector3d& long_tip_mm,
                              double l2, double max_length_mismatch_mm = 0.5);
AxisCalibration calibrateAxis(const PivotResult& short_drill, double l1, const PivotResult& long_drill, double l2,
                              double max_length_mismatch_mm = 0.5);

// One snapshot of the paper's recorded data at time t_k: the markers (world, mm, same order at
// every time) and the endpoint P_tk found by the pivot calibration (world, mm).
struct MarkerSnapshot {
    std::vector<Eigen::Vector3d> markers;
    Eigen::Vector3d endpoint_mm = Eigen::Vector3d::Zero();
};

// The paper's formulation; the result's points are in the world frame at t2.
struct AxisFromMarkers {
    AxisCalibration axis;
    Eigen::Isometry3d t1_to_t2 = Eigen::Isometry3d::Identity();  // (R12, T12), eq. 14
    double fit_fre_mm = 0.0;                                     // RMS marker residual of that fit
};
AxisFromMarkers calibrateAxisFromMarkers(const MarkerSnapshot& t1, double l1, const MarkerSnapshot& t2, double l2,
                                         double max_length_mismatch_mm = 0.5);

// Eq. 18: the endpoint of a replacement drill of effective length l3 (tool frame),
// P_t = (P_t2 - P'_t1) (l3 - l1) / (l2 - l1) + P'_t1.
Eigen::Vector3d replacementDrillTip(const AxisCalibration& axis, double l3);

// Eq. 13: the tip in the world frame for a tool pose (tool -> world).
Eigen::Vector3d tipInWorld(const Eigen::Vector3d& tip_mm, const Eigen::Isometry3d& tool_to_world);
// Eq. 17: the axis direction in the world frame, v_r = R_tg v. (The paper writes "+ T_tg", which
// applies to points, not to a direction.) Unit.
Eigen::Vector3d axisInWorld(const AxisCalibration& axis, const Eigen::Isometry3d& tool_to_world);

}  // namespace trident::instrument_calibration
