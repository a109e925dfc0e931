#include "trident/registration/result_json.hpp"

namespace trident::registration {

nlohmann::json toJson(const PairedResult& result, const std::vector<Eigen::Vector3d>& targets,
                      const PairedOptions& options) {
    using nlohmann::json;
    json matrix = json::array();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) matrix.push_back(result.moving_to_fixed.matrix().matrix()(r, c));
    json j;
    j["transform"] = {{"from", result.moving_to_fixed.from()}, {"to", result.moving_to_fixed.to()}, {"matrix", matrix}};
    j["fiducials"] = result.fre_mm.size();
    j["fre_mm"] = result.fre_mm;
    j["fre_rms_mm"] = result.fre_rms_mm;
    j["correspondence"] = result.correspondence;
    j["outlier"] = result.outlier < 0 ? json(nullptr) : json{{"index", result.outlier}, {"reason", result.outlier_reason}};
    j["targets"] = json::array();
    for (std::size_t i = 0; i < targets.size() && i < result.predicted_tre_mm.size(); ++i) {
        j["targets"].push_back({{"point", {targets[i].x(), targets[i].y(), targets[i].z()}},
                                {"predicted_tre_mm", result.predicted_tre_mm[i]}});
    }
    j["parameters"] = {{"fle_mm", options.fle_mm},
                       {"outlier_factor", options.outlier_factor},
                       {"find_correspondence", options.find_correspondence},
                       {"min_line_spread_mm", options.min_line_spread_mm}};
    j["warnings"] = result.warnings;
    return j;
}

}  // namespace trident::registration
