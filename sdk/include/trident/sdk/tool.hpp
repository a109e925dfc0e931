#pragma once
// Rigid marker template (tool) definitions, BRIEF section 4.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace trident {

struct ToolDefinition {
    std::string name;
    std::vector<Eigen::Vector3d> markers;  // mm, tool frame
    std::optional<Eigen::Vector3d> tip;    // mm, tool frame
    std::optional<Eigen::Vector3d> axis;   // unit direction, tool frame
    double max_fre_mm = 0.5;               // above this the pose is BAD_FIT
};

}  // namespace trident
