#pragma once
// The plan file:
//
//   {"series_uid": "1.2.826...",                               the image series the plan is in
//    "implant": {"system": "...", "id": "...", "diameter_mm": 4.1, "length_mm": 10},
//    "entry_mm": [x, y, z], "apex_mm": [x, y, z],              image (LPS) frame, mm
//    "findings": [{"name": "nerve_distance", "severity": "info"|"warning"|"error",
//                  "message": "...", "value": 3.2 | null}]}    optional; null = not applicable
//
// Unknown keys are errors; every error names the file (or `where`) and the JSON pointer.
#include <filesystem>
#include <string>

#include "trident/config/json_reader.hpp"
#include "trident/sdk/planner.hpp"

namespace trident::planning {

nlohmann::json planToJson(const trident::ImplantPlan& plan);
trident::ImplantPlan readPlan(const config::JsonReader& node);
trident::ImplantPlan planFromJson(const nlohmann::json& json, const std::string& where);
// Writes the JSON (indented); a file that cannot be written is a ConfigError naming it.
void savePlan(const trident::ImplantPlan& plan, const std::filesystem::path& file);
trident::ImplantPlan loadPlan(const std::filesystem::path& file);

nlohmann::json findingToJson(const trident::Finding& finding);

}  // namespace trident::planning
