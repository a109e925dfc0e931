#include "trident/surface_registration/result_json.hpp"

namespace trident::surface_registration {
namespace {

using nlohmann::json;

json pointJson(const Eigen::Vector3d& p) { return json::array({p.x(), p.y(), p.z()}); }

json fitJson(const TraceFit& fit) {
    json j;
    j["surface_rms_mm"] = fit.surface_rms_mm;
    j["points_total"] = fit.points_total;
    j["points_duplicate"] = fit.points_duplicate;
    j["points_used"] = fit.points_used;
    j["points_rejected"] = fit.points_rejected;
    j["iterations"] = fit.iterations;
    j["converged"] = fit.converged;
    j["teeth_traced"] = fit.teeth_traced;
    j["teeth"] = json::array();
    for (const auto& t : fit.teeth) j["teeth"].push_back({{"component", t.component}, {"points", t.points}});
    j["landmark_error_mm"] = fit.landmark_error_mm;
    json ev = json::array();
    for (int k = 0; k < 6; ++k) ev.push_back(fit.conditioning.eigenvalues[k]);
    j["conditioning"] = {{"eigenvalues", ev},
                         {"ratio", fit.conditioning.ratio},
                         {"weak_directions", fit.conditioning.weak_directions}};
    j["warnings"] = fit.warnings;
    return j;
}

}  // namespace

json toJson(const TraceOptions& o) {
    return {{"trim_fraction", o.trim_fraction},
            {"coarse_gate_mm", o.coarse_gate_mm},
            {"gate_mm", o.gate_mm},
            {"max_normal_angle_deg", o.max_normal_angle_deg},
            {"normal_neighbours", o.normal_neighbours},
            {"tip_radius_mm", o.tip_radius_mm},
            {"max_iterations", o.max_iterations},
            {"convergence_mm", o.convergence_mm},
            {"min_points", o.min_points},
            {"duplicate_mm", o.duplicate_mm},
            {"max_duplicate_fraction", o.max_duplicate_fraction},
            {"min_landmark_spread_mm", o.min_landmark_spread_mm},
            {"max_landmark_error_mm", o.max_landmark_error_mm},
            {"min_teeth", o.min_teeth},
            {"min_points_per_tooth", o.min_points_per_tooth},
            {"min_conditioning", o.min_conditioning},
            {"max_surface_rms_mm", o.max_surface_rms_mm},
            {"max_rejected_fraction", o.max_rejected_fraction}};
}

json toJson(const TraceResult& result, const TraceOptions& options) {
    json j = {{"accepted", true}, {"method", "trace"}};
    json matrix = json::array();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) matrix.push_back(result.reference_to_image.matrix().matrix()(r, c));
    j["transform"] = {{"from", result.reference_to_image.from()},
                      {"to", result.reference_to_image.to()},
                      {"matrix", matrix}};
    j.update(fitJson(result));
    j["targets"] = json::array();
    for (const auto& t : result.targets) {
        j["targets"].push_back({{"point", pointJson(t.point_mm)}, {"predicted_tre_mm", t.predicted_tre_mm}});
    }
    j["parameters"] = toJson(options);
    return j;
}

json toJson(const TraceRefused& refusal, const TraceOptions& options) {
    json j = {{"accepted", false},
              {"method", "trace"},
              {"reason", std::string(toString(refusal.reason()))},
              {"message", refusal.what()}};
    j["fit"] = refusal.fit().points_total == 0 ? json(nullptr) : fitJson(refusal.fit());
    j["parameters"] = toJson(options);
    return j;
}

}  // namespace trident::surface_registration
