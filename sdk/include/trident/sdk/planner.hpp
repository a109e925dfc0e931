#pragma once
// Implant planners: a planned implant in the image frame and its safety findings.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "trident/sdk/config.hpp"
#include "trident/sdk/volume.hpp"

namespace trident {

struct ImplantSpec {
    std::string system;
    std::string id;
    double diameter_mm = 0.0;
    double length_mm = 0.0;
};

struct Finding {
    std::string name;      // e.g. "nerve_distance"
    std::string severity;  // "info" | "warning" | "error"
    std::string message;
    double value = 0.0;
};

struct ImplantPlan {
    std::string series_uid;
    ImplantSpec implant;
    Eigen::Vector3d entry_mm = Eigen::Vector3d::Zero();  // image frame
    Eigen::Vector3d apex_mm = Eigen::Vector3d::Zero();   // image frame
    std::vector<Finding> findings;
};

class Planner {
public:
    virtual ~Planner() = default;
    virtual void configure(const PluginConfig& config) = 0;
    // Checks a plan against the volume and fills its findings.
    virtual ImplantPlan check(const Volume& volume, ImplantPlan plan) = 0;
};

}  // namespace trident
