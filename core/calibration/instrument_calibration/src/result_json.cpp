#include "trident/instrument_calibration/result_json.hpp"

#include <cmath>


namespace trident::instrument_calibration {
namespace {

using config::jsonVector;

config::Json points(const std::vector<Eigen::Vector3d>& pts) {
    config::Json a = config::Json::array();
    for (const auto& p : pts) a.push_back(jsonVector(p));
    return a;
}

// JSON has no infinity: an unbounded condition number is written as null.
config::Json number(double v) { return std::isfinite(v) ? config::Json(v) : config::Json(nullptr); }

}  // namespace

config::Json toJson(const PivotResult& r, bool include_residuals) {
    config::Json j;
    j["method"] = std::string(toString(r.method));
    j["tip_offset_mm"] = jsonVector(r.tip_offset_mm);
    j["pivot_point_mm"] = jsonVector(r.pivot_point_mm);
    j["rms_mm"] = r.rms_mm;
    j["rms_component_mm"] = jsonVector(r.rms_component_mm);
    j["max_residual_mm"] = r.max_residual_mm;
    j["samples_used"] = r.samples_used;
    j["samples_rejected"] = r.samples_rejected;
    j["rejected"] = r.rejected;
    j["rotation_spread_deg"] = {{"max", r.rotation_spread.max_deg}, {"principal", jsonVector(r.rotation_spread.principal_deg)}};
    j["condition_number"] = number(r.condition_number);
    j["iterations"] = r.iterations;
    j["rejection_threshold_mm"] = r.rejection_threshold_mm;
    j["warnings"] = r.warnings;
    if (include_residuals) {
        config::Json a = config::Json::array();
        for (const auto& e : r.residuals) {
            a.push_back({{"index", e.index},
                         {"residual_mm", jsonVector(e.residual_mm)},
                         {"distance_mm", e.distance_mm},
                         {"used", e.used}});
        }
        j["residuals"] = a;
    }
    return j;
}

config::Json toJson(const AxisCalibration& a) {
    config::Json j;
    j["short_tip_mm"] = jsonVector(a.short_tip_mm);
    j["long_tip_mm"] = jsonVector(a.long_tip_mm);
    j["vector_mm"] = jsonVector(a.vector_mm);
    j["axis"] = jsonVector(a.axis);
    j["short_length_mm"] = a.short_length_mm;
    j["long_length_mm"] = a.long_length_mm;
    j["tip_distance_mm"] = a.tip_distance_mm;
    j["length_mismatch_mm"] = a.length_mismatch_mm;
    j["warnings"] = a.warnings;
    return j;
}

config::Json toJson(const DrillCalibration& d) {
    config::Json j;
    config::Json t = config::Json::array();
    const Eigen::Matrix4d m = d.drill_model_to_tool.matrix();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) t.push_back(m(r, c));
    j["drill_model_to_tool"] = t;
    j["model_points"] = points(d.model_points);
    j["tool_points"] = points(d.tool_points);
    j["fre_mm"] = d.fre_mm;
    j["residuals_mm"] = d.residuals_mm;
    j["artificial_third_point"] = d.artificial_third_point;
    return j;
}

}  // namespace trident::instrument_calibration
