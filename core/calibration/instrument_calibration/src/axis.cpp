#include "trident/instrument_calibration/axis.hpp"

#include <cmath>
#include <sstream>

#include "trident/instrument_calibration/pivot.hpp"
#include "trident/instrument_calibration/refusal.hpp"
#include "trident/tool_identification/rigid_fit.hpp"

namespace trident::instrument_calibration {
namespace {

constexpr double kMinTipDistanceMm = 1e-3;

}  // namespace

AxisCalibration calibrateAxis(const Eigen::Vector3d& short_tip_mm, double l1, const Eigen::Vector3d& long_tip_mm,
                              double l2, double max_length_mismatch_mm) {
    if (!short_tip_mm.allFinite() || !long_tip_mm.allFinite() || !std::isfinite(l1) || !std::isfinite(l2)) {
        throw CalibrationRefused(RefusalReason::NON_FINITE_INPUT, "axis calibration: a tip or a drill length is not finite");
    }
    if (!(l1 > 0.0) || !(l2 > l1)) {
        throw CalibrationRefused(RefusalReason::INVALID_INPUT,
                                 "axis calibration needs 0 < l1 < l2 (short, then long drill), got l1 = " + formatNumber(l1) +
                                     " mm, l2 = " + formatNumber(l2) + " mm",
                                 l1, l2);
    }
    AxisCalibration a;
    a.short_tip_mm = short_tip_mm;
    a.long_tip_mm = long_tip_mm;
    a.vector_mm = long_tip_mm - short_tip_mm;  // eq. 16
    a.tip_distance_mm = a.vector_mm.norm();
    if (!(a.tip_distance_mm >= kMinTipDistanceMm)) {
        throw CalibrationRefused(RefusalReason::INVALID_INPUT,
                                 "axis calibration: the short and long drill tips are " + formatNumber(a.tip_distance_mm) +
                                     " mm apart (at least " + formatNumber(kMinTipDistanceMm) + " mm needed)",
                                 a.tip_distance_mm, kMinTipDistanceMm);
    }
    a.axis = a.vector_mm / a.tip_distance_mm;
    a.short_length_mm = l1;
    a.long_length_mm = l2;
    a.length_mismatch_mm = a.tip_distance_mm - (l2 - l1);
    if (std::abs(a.length_mismatch_mm) > max_length_mismatch_mm) {
        a.warnings.push_back("the tips are " + formatNumber(a.tip_distance_mm) + " mm apart but the drill lengths differ by " +
                             formatNumber(l2 - l1) + " mm (mismatch " + formatNumber(a.length_mismatch_mm) +
                             " mm): check the lengths and the pivot calibrations");
    }
    return a;
}

AxisCalibration calibrateAxis(const PivotResult& short_drill, double l1, const PivotResult& long_drill, double l2,
                              double max_length_mismatch_mm) {
    return calibrateAxis(short_drill.tip_offset_mm, l1, long_drill.tip_offset_mm, l2, max_length_mismatch_mm);
}

AxisFromMarkers calibrateAxisFromMarkers(const MarkerSnapshot& t1, double l1, const MarkerSnapshot& t2, double l2,
                                         double max_length_mismatch_mm) {
    // Eq. 14: (R12, T12) minimising |P_02 - R12 P_01 - T12|.
    const auto fit = tool_identification::fitRigid(t1.markers, t2.markers, {}, tool_identification::Weighting::UNIT);
    if (!fit.valid) {
        const bool finite_input = t1.endpoint_mm.allFinite() && t2.endpoint_mm.allFinite() &&
                                  fit.message != "non-finite input";
        throw CalibrationRefused(finite_input ? RefusalReason::INVALID_INPUT : RefusalReason::NON_FINITE_INPUT,
                                 "axis calibration: the rigid fit of the markers at t1 onto those at t2 (eq. 14) failed (" +
                                     fit.message + ")");
    }
    AxisFromMarkers out;
    out.t1_to_t2 = fit.transform;
    out.fit_fre_mm = fit.fre_mm;
    const Eigen::Vector3d p1 = fit.transform * t1.endpoint_mm;  // eq. 15
    out.axis = calibrateAxis(p1, l1, t2.endpoint_mm, l2, max_length_mismatch_mm);
    return out;
}

Eigen::Vector3d replacementDrillTip(const AxisCalibration& axis, double l3) {
    const double l1 = axis.short_length_mm, l2 = axis.long_length_mm;
    if (!std::isfinite(l3) || !(l3 > 0.0)) {
        throw CalibrationRefused(RefusalReason::INVALID_INPUT,
                                 "replacement drill: expected a positive drill length, got " + formatNumber(l3) + " mm", l3);
    }
    if (!(l2 > l1)) throw CalibrationRefused(RefusalReason::INVALID_INPUT, "replacement drill: the axis calibration is not set");
    return (axis.long_tip_mm - axis.short_tip_mm) * ((l3 - l1) / (l2 - l1)) + axis.short_tip_mm;  // eq. 18
}

Eigen::Vector3d tipInWorld(const Eigen::Vector3d& tip_mm, const Eigen::Isometry3d& tool_to_world) {
    return tool_to_world * tip_mm;  // eq. 13
}

Eigen::Vector3d axisInWorld(const AxisCalibration& axis, const Eigen::Isometry3d& tool_to_world) {
    return (tool_to_world.linear() * axis.axis).normalized();  // eq. 17 (a direction)
}

}  // namespace trident::instrument_calibration
