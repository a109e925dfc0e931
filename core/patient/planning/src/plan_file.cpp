#include "trident/planning/plan_file.hpp"

#include <cmath>
#include <fstream>
#include <limits>

#include "trident/sdk/errors.hpp"

namespace trident::planning {
namespace {

using config::jsonVector;

}  // namespace

nlohmann::json findingToJson(const trident::Finding& f) {
    config::Json j{{"name", f.name}, {"severity", f.severity}, {"message", f.message}};
    j["value"] = std::isfinite(f.value) ? config::Json(f.value) : config::Json(nullptr);
    return j;
}

nlohmann::json planToJson(const trident::ImplantPlan& plan) {
    config::Json j;
    j["series_uid"] = plan.series_uid;
    j["implant"] = {{"system", plan.implant.system},
                    {"id", plan.implant.id},
                    {"diameter_mm", plan.implant.diameter_mm},
                    {"length_mm", plan.implant.length_mm}};
    j["entry_mm"] = jsonVector(plan.entry_mm);
    j["apex_mm"] = jsonVector(plan.apex_mm);
    j["findings"] = config::Json::array();
    for (const auto& f : plan.findings) j["findings"].push_back(findingToJson(f));
    return j;
}

trident::ImplantPlan readPlan(const config::JsonReader& node) {
    node.expectObject({"series_uid", "implant", "entry_mm", "apex_mm", "findings"});
    trident::ImplantPlan plan;
    plan.series_uid = node.requiredString("series_uid");
    const auto implant = node.child("implant");
    implant.expectObject({"system", "id", "diameter_mm", "length_mm"});
    plan.implant.system = implant.requiredString("system");
    plan.implant.id = implant.requiredString("id");
    plan.implant.diameter_mm = implant.requiredNumber("diameter_mm", 1.0, 10.0);
    plan.implant.length_mm = implant.requiredNumber("length_mm", 3.0, 30.0);
    plan.entry_mm = node.requiredVector3("entry_mm");
    plan.apex_mm = node.requiredVector3("apex_mm");
    if ((plan.apex_mm - plan.entry_mm).norm() < 1.0) {
        node.fail("apex_mm", "expected the apex at least 1 mm from the entry (the implant axis is undefined)");
    }
    for (const auto& f : node.array("findings", false)) {
        f.expectObject({"name", "severity", "message", "value"});
        trident::Finding finding;
        finding.name = f.requiredString("name");
        finding.severity = f.requiredString("severity");
        if (finding.severity != "info" && finding.severity != "warning" && finding.severity != "error") {
            f.fail("severity", "expected one of info, warning, error; got \"" + finding.severity + "\"");
        }
        finding.message = f.optionalString("message").value_or("");
        if (f.has("value") && f.node().at("value").is_null()) {
            finding.value = std::numeric_limits<double>::quiet_NaN();
        } else {
            finding.value = f.optionalNumber("value", std::numeric_limits<double>::quiet_NaN(),
                                             -std::numeric_limits<double>::max(),
                                             std::numeric_limits<double>::max());
        }
        plan.findings.push_back(std::move(finding));
    }
    return plan;
}

trident::ImplantPlan planFromJson(const nlohmann::json& json, const std::string& where) {
    return readPlan(config::JsonReader(json, where));
}

void savePlan(const trident::ImplantPlan& plan, const std::filesystem::path& file) {
    const config::Json j = planToJson(plan);
    (void)planFromJson(j, file.string());  // what is written must read back
    {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        if (!out) throw ConfigError(file.string(), "cannot be written");
        out << j.dump(2) << "\n";
        if (!out) throw ConfigError(file.string(), "writing failed");
    }
}

trident::ImplantPlan loadPlan(const std::filesystem::path& file) {
    const config::Json j = config::readJsonFile(file);
    return planFromJson(j, file.string());
}

}  // namespace trident::planning
