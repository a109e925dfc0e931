#pragma once
// The JSON form of a registration (what `trident register --json` prints).
#include <nlohmann/json.hpp>

#include "trident/registration/paired.hpp"

namespace trident::registration {

// {"transform": {"from", "to", "matrix": [16 row-major]}, "fre_mm": [...], "fre_rms_mm",
//  "correspondence": [...], "outlier": null | {"index", "reason"},
//  "targets": [{"point": [x, y, z], "predicted_tre_mm"}], "parameters": {...}, "warnings": [...]}
nlohmann::json toJson(const PairedResult& result, const std::vector<Eigen::Vector3d>& targets,
                      const PairedOptions& options);

}  // namespace trident::registration
