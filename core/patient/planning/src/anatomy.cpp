#include "trident/planning/anatomy.hpp"

#include "trident/planning/plan_file.hpp"

namespace trident::planning {
namespace {

using config::jsonVector;

}  // namespace

Anatomy readAnatomy(const config::JsonReader& root) {
    root.expectObject({"nerve_canal_mm", "nerve_canal_radius_mm", "teeth", "other_implants"});
    Anatomy a;
    for (const auto& p : root.array("nerve_canal_mm", false)) a.nerve_canal_mm.push_back(p.asVector3());
    a.nerve_canal_radius_mm = root.optionalNumber("nerve_canal_radius_mm", 1.2, 0.0, 5.0);
    if (!(a.nerve_canal_radius_mm > 0.0)) root.fail("nerve_canal_radius_mm", "expected a radius > 0 mm");
    for (const auto& t : root.array("teeth", false)) {
        t.expectObject({"fdi", "crown_mm", "apex_mm", "radius_mm"});
        if (!t.has("fdi")) t.fail("fdi", "required field is missing (expected an FDI tooth number, 11 to 88)");
        Anatomy::Tooth tooth;
        tooth.fdi = static_cast<int>(t.optionalInteger("fdi", 0, 11, 88));
        tooth.crown_mm = t.requiredVector3("crown_mm");
        tooth.apex_mm = t.requiredVector3("apex_mm");
        tooth.radius_mm = t.requiredNumber("radius_mm", 0.1, 10.0);
        a.teeth.push_back(tooth);
    }
    for (const auto& p : root.array("other_implants", false)) a.other_implants.push_back(readPlan(p));
    return a;
}

Anatomy anatomyFromJson(const nlohmann::json& json, const std::string& where) {
    return readAnatomy(config::JsonReader(json, where));
}

Anatomy loadAnatomy(const std::filesystem::path& file) {
    const config::Json j = config::readJsonFile(file);
    return anatomyFromJson(j, file.string());
}

nlohmann::json anatomyToJson(const Anatomy& a) {
    config::Json j;
    j["nerve_canal_mm"] = config::Json::array();
    for (const auto& p : a.nerve_canal_mm) j["nerve_canal_mm"].push_back(jsonVector(p));
    j["nerve_canal_radius_mm"] = a.nerve_canal_radius_mm;
    j["teeth"] = config::Json::array();
    for (const auto& t : a.teeth) {
        j["teeth"].push_back(
            {{"fdi", t.fdi}, {"crown_mm", jsonVector(t.crown_mm)}, {"apex_mm", jsonVector(t.apex_mm)}, {"radius_mm", t.radius_mm}});
    }
    j["other_implants"] = config::Json::array();
    for (const auto& p : a.other_implants) j["other_implants"].push_back(planToJson(p));
    return j;
}

}  // namespace trident::planning
