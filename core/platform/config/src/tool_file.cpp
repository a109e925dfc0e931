#include "trident/config/tool_file.hpp"

#include <Eigen/Geometry>

namespace trident::config {

ToolDefinition readToolDefinition(const JsonReader& node) {
    node.expectObject({"name", "markers", "tip", "axis", "max_fre_mm"});
    ToolDefinition tool;
    tool.name = node.requiredString("name");
    for (const auto& m : node.array("markers")) tool.markers.push_back(m.asVector3());
    if (tool.markers.size() < 3) {
        node.fail("markers", "a tool needs at least 3 markers, got " + std::to_string(tool.markers.size()));
    }
    for (std::size_t i = 0; i < tool.markers.size(); ++i) {
        for (std::size_t j = i + 1; j < tool.markers.size(); ++j) {
            if ((tool.markers[i] - tool.markers[j]).norm() < 1.0) {
                node.fail("markers", "markers " + std::to_string(i) + " and " + std::to_string(j) +
                                         " are less than 1 mm apart");
            }
        }
    }
    // Non-collinear: the largest cross product spanned from marker 0 must be clearly non-zero.
    double best = 0.0;
    for (std::size_t i = 1; i < tool.markers.size(); ++i) {
        for (std::size_t j = i + 1; j < tool.markers.size(); ++j) {
            const Eigen::Vector3d a = tool.markers[i] - tool.markers[0];
            const Eigen::Vector3d b = tool.markers[j] - tool.markers[0];
            best = std::max(best, a.cross(b).norm() / (a.norm() * b.norm()));
        }
    }
    if (best < 0.05) node.fail("markers", "markers are collinear; a rigid pose needs non-collinear markers");
    tool.tip = node.optionalVector3("tip");
    if (auto axis = node.optionalVector3("axis")) {
        if (axis->norm() < 1e-9) node.fail("axis", "expected a non-zero direction");
        tool.axis = axis->normalized();
    }
    tool.max_fre_mm = node.optionalNumber("max_fre_mm", tool.max_fre_mm, 1e-6, 100.0);
    return tool;
}

ToolDefinition loadToolFile(const std::filesystem::path& path) {
    const Json j = readJsonFile(path);
    return readToolDefinition(JsonReader(j, path.string()));
}

Json toJson(const ToolDefinition& tool) {
    Json j;
    j["name"] = tool.name;
    j["markers"] = Json::array();
    for (const auto& m : tool.markers) j["markers"].push_back({m.x(), m.y(), m.z()});
    if (tool.tip) j["tip"] = {tool.tip->x(), tool.tip->y(), tool.tip->z()};
    if (tool.axis) j["axis"] = {tool.axis->x(), tool.axis->y(), tool.axis->z()};
    j["max_fre_mm"] = tool.max_fre_mm;
    return j;
}

}  // namespace trident::config
