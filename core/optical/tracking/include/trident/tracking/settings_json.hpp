#pragma once
// Pipeline settings from JSON (the trinocular tracker plugin's "params"); errors name the field.
//   {"mode": "full"|"roi", "detection": {"threshold_dn", "auto_k", "min_area_px", "max_area_px",
//    "max_elongation", "max_blobs"}, "matching": {"epipolar_tolerance_px", "transfer_tolerance_px",
//    "sigma_px"}, "desync_tolerance_ms", "identification_tolerance_mm"}
#include "trident/config/json_reader.hpp"
#include "trident/tracking/pipeline.hpp"

namespace trident::tracking {

// Reads the keys above from `node`; keys in `extra_allowed` are left to the caller.
PipelineSettings readPipelineSettings(const config::JsonReader& node, const std::vector<std::string>& extra_allowed = {});

}  // namespace trident::tracking
