#pragma once
// Reading plans, actual trajectories and trial series for `trident report`. Errors are
// trident::ConfigError naming the file and the JSON field.
#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "trident/config/json_reader.hpp"
#include "trident/deviation/report.hpp"

namespace trident::deviation {

struct PlanAxis {
    Eigen::Vector3d entry = Eigen::Vector3d::Zero();
    Eigen::Vector3d apex = Eigen::Vector3d::Zero();
    double implant_diameter_mm = 0.0;  // "implant": {"diameter_mm"} when given (0 = not known)
};
// Only "entry_mm"/"apex_mm" (core/patient/planning's planToJson) or "entry"/"apex" are read, and the implant's
// "diameter_mm" when the plan has an "implant" object with one; other keys are left to the plan's
// owner. Refuses coincident entry and apex.
PlanAxis planAxisFromJson(const config::JsonReader& node);
PlanAxis loadPlanAxis(const std::filesystem::path& file);

// The actual trajectory: {"entry": [..], "apex": [..]} (or entry_mm / apex_mm), or
// {"borehole_points": [[x, y, z], ...]} measured on the hole's axis or wall, or
// {"tip_path": [[x, y, z], ...]}: drill-tip positions logged by navigation while drilling. Points
// are fitted by PCA (boreholeEndpoints). Optional "label".
struct ActualAxis {
    Eigen::Vector3d entry = Eigen::Vector3d::Zero();
    Eigen::Vector3d apex = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> points;  // empty for given endpoints
    std::optional<LineFit> fit;
    std::string label;
};
ActualAxis actualAxisFromJson(const config::JsonReader& node, const PlanAxis& plan);
ActualAxis loadActualAxis(const std::filesystem::path& file, const PlanAxis& plan);

TrialRecord makeTrialRecord(std::string label, const PlanAxis& plan, const ActualAxis& actual);

// {"trials": [{"label": .., "plan": {..} | "plan.json", "actual": {..} | "actual.json"}, ...],
//  "parameters": {..}}; relative paths are resolved against the file's folder.
struct TrialSeries {
    std::vector<TrialRecord> trials;
    nlohmann::json parameters = nlohmann::json::object();
};
TrialSeries loadTrialSeries(const std::filesystem::path& file);

}  // namespace trident::deviation
