#include "trident/registration/result_json.hpp"

#include <cmath>

namespace trident::registration {
namespace {

using nlohmann::json;

json matrixJson(const Eigen::Isometry3d& t) {
    json matrix = json::array();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) matrix.push_back(t.matrix()(r, c));
    return matrix;
}

json pointJson(const Eigen::Vector3d& p) { return json::array({p.x(), p.y(), p.z()}); }

}  // namespace

json toJson(const PairedResult& result, const std::vector<Eigen::Vector3d>& targets, const PairedOptions& options) {
    json j;
    j["accepted"] = true;
    j["transform"] = {{"from", result.moving_to_fixed.from()},
                      {"to", result.moving_to_fixed.to()},
                      {"matrix", matrixJson(result.moving_to_fixed.matrix())}};
    j["fiducials"] = result.fre_mm.size();
    j["fiducials_used"] = result.used.size();
    j["used"] = result.used;
    j["fre_mm"] = json::array();
    for (double e : result.fre_mm) j["fre_mm"].push_back(std::isnan(e) ? json(nullptr) : json(e));
    j["fre_rms_mm"] = result.fre_rms_mm;
    j["max_fre_mm"] = result.max_fre_mm;
    j["correspondence"] = json::array();
    for (int m : result.correspondence) j["correspondence"].push_back(m < 0 ? json(nullptr) : json(m));
    j["outliers"] = json::array();
    for (const auto& x : result.outliers) {
        j["outliers"].push_back({{"fiducial", x.fixed_index},
                                 {"tracker_point", x.moving_index},
                                 {"error_mm", x.error_mm},
                                 {"ratio", x.ratio},
                                 {"reason", x.reason}});
    }
    j["missing"] = result.missing;
    j["extra_tracker_points"] = result.extra_moving;
    if (result.before_exclusion) {
        const auto& b = *result.before_exclusion;
        j["before_exclusion"] = {{"fre_rms_mm", b.fre_rms_mm},
                                 {"fiducials", b.fiducials},
                                 {"translation_change_mm", b.translation_change_mm},
                                 {"rotation_change_deg", b.rotation_change_deg},
                                 {"matrix", matrixJson(b.moving_to_fixed.matrix())}};
    } else {
        j["before_exclusion"] = nullptr;
    }
    j["targets"] = json::array();
    for (std::size_t i = 0; i < targets.size() && i < result.predicted_tre_mm.size(); ++i) {
        j["targets"].push_back({{"point", pointJson(targets[i])}, {"predicted_tre_mm", result.predicted_tre_mm[i]}});
    }
    j["parameters"] = {{"fle_mm", options.fle_mm},
                       {"outlier_factor", options.outlier_factor},
                       {"ordered", options.ordered},
                       {"min_line_spread_mm", options.min_line_spread_mm},
                       {"min_fiducials", options.min_fiducials},
                       {"max_fre_mm", options.max_fre_mm},
                       {"max_fiducial_error_mm", options.max_fiducial_error_mm}};
    j["warnings"] = result.warnings;
    return j;
}

json toJson(const FitRefused& refusal, const PairedOptions& options) {
    json j;
    j["accepted"] = false;
    j["reason"] = std::string(toString(refusal.reason()));
    j["message"] = refusal.what();
    j["retouch"] = refusal.retouch();
    j["fit"] = refusal.fit().used.empty() ? json(nullptr) : toJson(refusal.fit(), {}, options);
    return j;
}

json toJson(const LandmarkCheck& check) {
    return {{"image", pointJson(check.image_mm)},
            {"mapped", pointJson(check.mapped_mm)},
            {"distance_mm", check.distance_mm},
            {"limit_mm", check.limit_mm},
            {"alarm", check.alarm}};
}

}  // namespace trident::registration
