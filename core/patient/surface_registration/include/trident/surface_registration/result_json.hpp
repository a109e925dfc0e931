#pragma once
// The JSON form of a trace registration, in the shape of trident/registration/result_json.hpp.
#include <nlohmann/json.hpp>

#include "trident/surface_registration/trace.hpp"

namespace trident::surface_registration {

// {"accepted": true, "method": "trace",
//  "transform": {"from": "reference", "to": "image", "matrix": [16 numbers, row-major]},
//  "surface_rms_mm", "points_total", "points_duplicate", "points_used", "points_rejected", "iterations",
//  "converged", "teeth_traced", "teeth": [{"component", "points"}], "landmark_error_mm": [...],
//  "conditioning": {"eigenvalues": [6, ascending], "ratio", "weak_directions": [...]},
//  "targets": [{"point": [x, y, z], "predicted_tre_mm"}], "parameters": {...}, "warnings": [...]}
nlohmann::json toJson(const TraceResult& result, const TraceOptions& options);

// {"accepted": false, "method": "trace", "reason": "poor_fit", "message": "...",
//  "fit": {the figures above without transform and targets} | null (input refusals)}
nlohmann::json toJson(const TraceRefused& refusal, const TraceOptions& options);

nlohmann::json toJson(const TraceOptions& options);  // the "parameters" object

}  // namespace trident::surface_registration
