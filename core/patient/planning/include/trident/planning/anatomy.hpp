#pragma once
// The anatomy a plan is checked against, in the image (LPS) frame, mm. In a clinical case the
// planner user traces it; in the phantom it comes from the phantom's ground truth. File form:
//
//   {"nerve_canal_mm": [[x, y, z], ...],      optional: canal centreline (polyline); absent or
//                                             empty = not traced (the nerve check then warns)
//    "nerve_canal_radius_mm": 1.2,            optional, default 1.2, in (0, 5]
//    "teeth": [{"fdi": 45, "crown_mm": [...], "apex_mm": [...], "radius_mm": 3.0}],   optional
//    "other_implants": [<plan objects, see plan_file.hpp>]}                          optional
//
// A tooth is the tube of radius_mm around its crown-apex segment (rounded ends).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "trident/config/json_reader.hpp"
#include "trident/sdk/planner.hpp"

namespace trident::planning {

struct Anatomy {
    std::vector<Eigen::Vector3d> nerve_canal_mm;
    double nerve_canal_radius_mm = 1.2;
    struct Tooth {
        int fdi = 0;
        Eigen::Vector3d crown_mm = Eigen::Vector3d::Zero(), apex_mm = Eigen::Vector3d::Zero();
        double radius_mm = 0.0;
    };
    std::vector<Tooth> teeth;
    std::vector<trident::ImplantPlan> other_implants;
};

Anatomy readAnatomy(const config::JsonReader& root);
Anatomy anatomyFromJson(const nlohmann::json& json, const std::string& where);
Anatomy loadAnatomy(const std::filesystem::path& file);
nlohmann::json anatomyToJson(const Anatomy& anatomy);

}  // namespace trident::planning
