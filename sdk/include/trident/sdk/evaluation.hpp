#pragma once
// Post-operative evaluation: where the implant actually is, from a scan taken after surgery, against
// the plan (paper section 3, Fig. 9, Table 1).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "trident/sdk/config.hpp"
#include "trident/sdk/frames.hpp"
#include "trident/sdk/planner.hpp"
#include "trident/sdk/volume.hpp"

namespace trident {

struct PostopEvaluation {
    bool accepted = true;
    std::string refusal;  // when refused: a reason code (lower case: "small_overlap", "implant_not_found", ...)
    std::string message;  // when refused: a complete sentence
    RigidTransform postop_to_preop;  // postop_image -> image
    Eigen::Vector3d actual_entry_mm = Eigen::Vector3d::Zero();  // pre-op image frame (LPS mm)
    Eigen::Vector3d actual_apex_mm = Eigen::Vector3d::Zero();
    double entry_mm = 0.0, exit_mm = 0.0, angle_deg = 0.0, depth_mm = 0.0;
    std::vector<std::string> warnings;
    std::string report_json = "{}";  // the evaluator's full result (registration, implant fit)
};

class PostopEvaluator {
public:
    virtual ~PostopEvaluator() = default;
    virtual void configure(const PluginConfig& config) = 0;
    // Registers `postop` to `preop`, finds the implant near the plan and measures it. When
    // `figures_dir` is not empty, pictures of the result are written there.
    virtual PostopEvaluation evaluate(const Volume& preop, const Volume& postop, const ImplantPlan& plan,
                                      const std::filesystem::path& figures_dir) = 0;
};

}  // namespace trident
