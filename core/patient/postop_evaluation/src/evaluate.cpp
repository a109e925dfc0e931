// Post-operative evaluation: registration, implant fit, deviation (see evaluate.hpp).
#include "trident/postop_evaluation/evaluate.hpp"

namespace trident::postop_evaluation {
namespace {

nlohmann::json point(const Eigen::Vector3d& p) { return nlohmann::json::array({p.x(), p.y(), p.z()}); }

}  // namespace

Evaluation evaluate(const Volume& preop, const Volume& postop, const ImplantPlan& plan, const EvaluationOptions& options) {
    if (!plan.entry_mm.allFinite() || !plan.apex_mm.allFinite() || (plan.apex_mm - plan.entry_mm).norm() < 1.0) {
        throw EvaluationRefused(RefusalReason::INVALID_INPUT,
                                "The plan's entry and apex must be finite and at least 1 mm apart.");
    }
    Evaluation e;
    e.planned_entry_mm = plan.entry_mm;
    e.planned_apex_mm = plan.apex_mm;
    e.registration = registerRigid(preop, postop, 0.5 * (plan.entry_mm + plan.apex_mm), options.registration);
    const RigidTransform preop_to_postop = e.registration.postop_to_preop.inverse();
    e.implant = findImplant(postop, preop_to_postop.applyToPoint(plan.entry_mm), preop_to_postop.applyToPoint(plan.apex_mm),
                            plan.implant, options.implant);
    e.actual_entry_mm = e.registration.postop_to_preop.applyToPoint(e.implant.entry_mm);
    e.actual_apex_mm = e.registration.postop_to_preop.applyToPoint(e.implant.apex_mm);
    e.deviation = deviation::computeDeviation(plan.entry_mm, plan.apex_mm, e.actual_entry_mm, e.actual_apex_mm);
    return e;
}

nlohmann::json toJson(const Evaluation& e) {
    const RigidResult& r = e.registration;
    nlohmann::json matrix = nlohmann::json::array();
    const Eigen::Matrix4d m = r.postop_to_preop.matrix().matrix();
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) matrix.push_back(m(i, j));
    return {
        {"entry_mm", e.deviation.entry_mm},
        {"exit_mm", e.deviation.exit_mm},
        {"angle_deg", e.deviation.angle_deg},
        {"depth_mm", e.deviation.depth_mm},
        {"actual", {{"entry", point(e.actual_entry_mm)}, {"apex", point(e.actual_apex_mm)}}},
        {"planned", {{"entry", point(e.planned_entry_mm)}, {"apex", point(e.planned_apex_mm)}}},
        {"registration",
         {{"metric", r.metric},
          {"iterations", r.iterations},
          {"postop_to_preop", matrix},
          {"quality",
           {{"initial_overlap", r.quality.initial_overlap},
            {"overlap", r.quality.overlap},
            {"last_level_motion_mm", r.quality.last_level_motion_mm},
            {"converged", r.quality.converged},
            {"stop_condition", r.quality.stop_condition},
            {"level_metrics", r.quality.level_metrics},
            {"level_iterations", r.quality.level_iterations},
            {"restarts", r.quality.restarts},
            {"restart_disagreement_mm", r.quality.restart_disagreement_mm}}}}},
        {"implant", {{"voxels", e.implant.voxels}, {"fit_rms_mm", e.implant.fit_rms_mm}}},
    };
}

}  // namespace trident::postop_evaluation
