#include "trident/instrument_calibration/drill.hpp"

#include <cmath>
#include <sstream>

#include "trident/instrument_calibration/refusal.hpp"
#include "trident/tool_identification/rigid_fit.hpp"

namespace trident::instrument_calibration {
namespace {

DrillCalibration fit(std::vector<Eigen::Vector3d> model, std::vector<Eigen::Vector3d> tool, bool artificial) {
    for (std::size_t i = 0; i < model.size(); ++i) {
        if (!model[i].allFinite() || !tool[i].allFinite()) {
            throw CalibrationRefused(RefusalReason::NON_FINITE_INPUT,
                                     "drill calibration: endpoint " + std::to_string(i) + " is not finite",
                                     static_cast<double>(i));
        }
    }
    const auto f = tool_identification::fitRigid(model, tool, {}, tool_identification::Weighting::UNIT);
    if (!f.valid) {
        throw CalibrationRefused(RefusalReason::INVALID_INPUT,
                                 "drill calibration: the rigid fit of the model endpoints onto the tool-frame "
                                 "endpoints failed (" + f.message + "); the bending drill's tip must be off the axis");
    }
    DrillCalibration d;
    d.drill_model_to_tool = f.transform;
    d.model_points = std::move(model);
    d.tool_points = std::move(tool);
    d.fre_mm = f.fre_mm;
    d.residuals_mm = f.residuals_mm;
    d.artificial_third_point = artificial;
    return d;
}

Eigen::Vector3d anyPerpendicular(const Eigen::Vector3d& v) {
    const Eigen::Vector3d u = v.normalized();
    Eigen::Vector3d other = std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    return u.cross(other).normalized();
}

}  // namespace

DrillCalibration calibrateDrillThreeBalls(const std::array<Eigen::Vector3d, 3>& model_tips,
                                          const std::array<Eigen::Vector3d, 3>& tool_tips) {
    return fit({model_tips.begin(), model_tips.end()}, {tool_tips.begin(), tool_tips.end()}, false);
}

DrillCalibration calibrateDrillTwoBalls(const Eigen::Vector3d& model_short, const Eigen::Vector3d& model_long,
                                        const Eigen::Vector3d& tool_short, const Eigen::Vector3d& tool_long) {
    if (!model_short.allFinite() || !model_long.allFinite() || !tool_short.allFinite() || !tool_long.allFinite()) {
        throw CalibrationRefused(RefusalReason::NON_FINITE_INPUT, "drill calibration: an endpoint is not finite");
    }
    const Eigen::Vector3d v1 = model_long - model_short;  // eq. 21
    const Eigen::Vector3d v2 = tool_long - tool_short;
    if (!(v1.norm() >= 1e-3) || !(v2.norm() >= 1e-3)) {
        throw CalibrationRefused(RefusalReason::INVALID_INPUT,
                                 "drill calibration: the short and long endpoints coincide (model " + formatNumber(v1.norm()) +
                                     " mm, tool " + formatNumber(v2.norm()) + " mm apart)");
    }
    Eigen::Vector3d v3 = v1.cross(v2);  // eq. 22
    if (v3.norm() <= 1e-12 * v1.norm() * v2.norm()) v3 = anyPerpendicular(v1);
    const Eigen::Vector3d n = v3.normalized();
    // Eq. 23: the artificial third pair, one unit (mm) along the normal from the short endpoints.
    return fit({model_short, model_long, model_short + n}, {tool_short, tool_long, tool_short + n}, true);
}

DrillCalibration calibrateDrillTwoBalls(const Eigen::Vector3d& model_short, const Eigen::Vector3d& model_long,
                                        const AxisCalibration& axis) {
    return calibrateDrillTwoBalls(model_short, model_long, axis.short_tip_mm, axis.long_tip_mm);
}

DrillCalibration calibrateDrillFromMarkers(const std::array<Eigen::Vector3d, 3>& model_tips,
                                           const std::array<MarkerSnapshot, 3>& snapshots) {
    std::array<Eigen::Vector3d, 3> at_t2;
    for (int k : {0, 2}) {
        const auto& s = snapshots[static_cast<std::size_t>(k)];
        const auto f = tool_identification::fitRigid(s.markers, snapshots[1].markers, {},
                                                     tool_identification::Weighting::UNIT);
        if (!f.valid) {
            throw CalibrationRefused(RefusalReason::INVALID_INPUT, "drill calibration: the rigid fit of the markers at t" +
                                                                       std::to_string(k + 1) +
                                                                       " onto those at t2 (eq. 14) failed (" +
                                                                       f.message + ")");
        }
        at_t2[static_cast<std::size_t>(k)] = f.transform * s.endpoint_mm;  // eq. 15 / P'_t3
    }
    at_t2[1] = snapshots[1].endpoint_mm;
    return calibrateDrillThreeBalls(model_tips, at_t2);
}

Eigen::Vector3d drillModelPointInWorld(const DrillCalibration& drill, const Eigen::Vector3d& model_point,
                                       const Eigen::Isometry3d& tool_to_world) {
    return tool_to_world * (drill.drill_model_to_tool * model_point);  // eq. 20
}

}  // namespace trident::instrument_calibration
