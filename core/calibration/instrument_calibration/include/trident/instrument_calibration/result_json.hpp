#pragma once
// JSON forms of the calibration results, as `trident calibrate ... --json` prints them.
//
// Pivot: {"method", "tip_offset_mm": [3], "pivot_point_mm": [3], "rms_mm", "rms_component_mm": [3],
//  "max_residual_mm", "samples_used", "samples_rejected", "rejected": [indices],
//  "rotation_spread_deg": {"max", "principal": [3]}, "condition_number", "iterations",
//  "rejection_threshold_mm", "warnings": [...], and with residuals
//  "residuals": [{"index", "residual_mm": [3], "distance_mm", "used"}]}.
#include "trident/config/json_reader.hpp"
#include "trident/instrument_calibration/axis.hpp"
#include "trident/instrument_calibration/drill.hpp"
#include "trident/instrument_calibration/pivot.hpp"

namespace trident::instrument_calibration {

config::Json toJson(const PivotResult& result, bool include_residuals = false);
// {"short_tip_mm", "long_tip_mm", "vector_mm", "axis", "short_length_mm", "long_length_mm",
//  "tip_distance_mm", "length_mismatch_mm", "warnings"}
config::Json toJson(const AxisCalibration& axis);
// {"drill_model_to_tool": [16, row-major], "model_points", "tool_points", "fre_mm", "residuals_mm",
//  "artificial_third_point"}
config::Json toJson(const DrillCalibration& drill);

}  // namespace trident::instrument_calibration
