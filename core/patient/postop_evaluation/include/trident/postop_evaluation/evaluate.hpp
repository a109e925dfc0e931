#pragma once
// Post-operative evaluation: the post-op CBCT registered to the pre-op one (rigid.hpp), the implant
// found in it near the plan (implant.hpp), its platform centre and apex mapped into the pre-op image
// frame and compared with the plan by core/patient/deviation (entry, exit, angle and depth deviation, paper
// section 3, Table 1). Refusals are those of the two steps, in that order.
#include <nlohmann/json.hpp>

#include "trident/deviation/deviation.hpp"
#include "trident/postop_evaluation/implant.hpp"
#include "trident/postop_evaluation/refusal.hpp"
#include "trident/postop_evaluation/rigid.hpp"
#include "trident/sdk/planner.hpp"
#include "trident/sdk/volume.hpp"

namespace trident::postop_evaluation {

struct EvaluationOptions {
    RigidOptions registration;
    ImplantOptions implant;
};

struct Evaluation {
    deviation::Deviation deviation;
    // Pre-op image frame (LPS, mm).
    Eigen::Vector3d actual_entry_mm = Eigen::Vector3d::Zero(), actual_apex_mm = Eigen::Vector3d::Zero();
    Eigen::Vector3d planned_entry_mm = Eigen::Vector3d::Zero(), planned_apex_mm = Eigen::Vector3d::Zero();
    RigidResult registration;
    FoundImplant implant;  // in the post-op frame
};

// `plan` is in the pre-op image frame. Throws EvaluationRefused.
Evaluation evaluate(const Volume& preop, const Volume& postop, const ImplantPlan& plan,
                    const EvaluationOptions& options = {});

// {"entry_mm", "exit_mm", "angle_deg", "depth_mm",
//  "actual": {"entry": [x,y,z], "apex": [..]}, "planned": {"entry", "apex"}   (pre-op frame, LPS mm),
//  "registration": {"metric", "iterations", "postop_to_preop": [16 numbers, row-major 4x4],
//                   "quality": {"initial_overlap", "overlap", "last_level_motion_mm", "converged",
//                               "stop_condition", "level_metrics", "level_iterations"}},
//  "implant": {"voxels", "fit_rms_mm"}}
nlohmann::json toJson(const Evaluation& evaluation);

}  // namespace trident::postop_evaluation
