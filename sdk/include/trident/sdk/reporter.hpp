#pragma once
// Reporters: deviation of what was done from what was planned.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "trident/sdk/config.hpp"
#include "trident/sdk/planner.hpp"

namespace trident {

struct Trial {
    std::string label;
    ImplantPlan plan;
    Eigen::Vector3d actual_entry_mm = Eigen::Vector3d::Zero();  // image frame
    Eigen::Vector3d actual_apex_mm = Eigen::Vector3d::Zero();
    // The measured points the actual axis was fitted to (a borehole, a logged tip path); may be empty.
    std::vector<Eigen::Vector3d> actual_points_mm;
};

struct TrialDeviation {
    std::string label;
    double entry_mm = 0.0;
    double exit_mm = 0.0;
    double angle_deg = 0.0;
    double depth_mm = 0.0;
};

class Reporter {
public:
    virtual ~Reporter() = default;
    virtual void configure(const PluginConfig& config) = 0;
    // Computes the deviations and writes the report files into `out_dir`.
    virtual std::vector<TrialDeviation> report(const std::vector<Trial>& trials,
                                               const std::filesystem::path& out_dir) = 0;
};

}  // namespace trident
