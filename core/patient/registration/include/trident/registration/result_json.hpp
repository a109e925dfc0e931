#pragma once
// The JSON form of a registration (what `trident register --json` prints).
#include <nlohmann/json.hpp>

#include "trident/registration/paired.hpp"

namespace trident::registration {

// {"accepted": true, "transform": {"from", "to", "matrix": [16 row-major]}, "fiducials", "fiducials_used",
//  "used": [...], "fre_mm": [... null where not used], "fre_rms_mm", "max_fre_mm",
//  "correspondence": [... null where not used], "outliers": [{"fiducial", "tracker_point", "error_mm",
//  "ratio", "reason"}], "missing": [...], "extra_tracker_points": [...],
//  "before_exclusion": null | {"fre_rms_mm", "fiducials", "translation_change_mm", "rotation_change_deg", "matrix"},
//  "targets": [{"point": [x, y, z], "predicted_tre_mm"}], "parameters": {...}, "warnings": [...]}
// Indices are 0-based in the JSON (the sentences count from 1).
nlohmann::json toJson(const PairedResult& result, const std::vector<Eigen::Vector3d>& targets,
                      const PairedOptions& options);

// The refused fit: {"accepted": false, "reason", "message", "retouch": [...], "fit": toJson(fit)}.
nlohmann::json toJson(const FitRefused& refusal, const PairedOptions& options);

// {"image", "mapped", "distance_mm", "limit_mm", "alarm"}.
nlohmann::json toJson(const LandmarkCheck& check);

}  // namespace trident::registration
