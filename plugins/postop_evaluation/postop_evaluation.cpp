// postop_evaluation: core/patient/postop_evaluation (ITK rigid registration of the post-operative CBCT to the
// pre-operative one, the implant found and fitted near the plan, deviations by core/patient/deviation) as a
// PostopEvaluator. Parameters: {"search_radius_mm", "metal_hu"} (see trident/postop_evaluation/*.hpp).
// A refusal (registration failed, implant not found) is returned as accepted = false with the reason.
#include "trident/postop_evaluation/evaluate.hpp"
#include "trident/postop_evaluation/figures.hpp"
#include "trident/sdk/sdk.hpp"

namespace {

namespace pe = trident::postop_evaluation;

class PostopEvaluation final : public trident::PostopEvaluator {
public:
    void configure(const trident::PluginConfig& config) override {
        const trident::PluginParams params(config);
        const auto& root = params.root();
        options_ = {};
        root.expectObject({"search_radius_mm", "metal_hu"});
        options_.implant.search_radius_mm =
            root.optionalNumber("search_radius_mm", options_.implant.search_radius_mm, 1.0, 50.0);
        // Metal: masked from the registration's metric, and what the implant is segmented from.
        const double metal_hu = root.optionalNumber("metal_hu", options_.implant.metal_hu, 500.0, 10000.0);
        options_.registration.metal_hu = metal_hu;
        options_.implant.metal_hu = metal_hu;
    }

    trident::PostopEvaluation evaluate(const trident::Volume& preop, const trident::Volume& postop,
                                       const trident::ImplantPlan& plan, const std::filesystem::path& figures) override {
        trident::PostopEvaluation out;
        try {
            const auto e = pe::evaluate(preop, postop, plan, options_);
            out.postop_to_preop = e.registration.postop_to_preop;
            out.actual_entry_mm = e.actual_entry_mm;
            out.actual_apex_mm = e.actual_apex_mm;
            out.entry_mm = e.deviation.entry_mm;
            out.exit_mm = e.deviation.exit_mm;
            out.angle_deg = e.deviation.angle_deg;
            out.depth_mm = e.deviation.depth_mm;
            auto j = pe::toJson(e);
            if (!figures.empty()) j["figures"] = pe::writeFigures(preop, postop, plan, e, figures);
            out.report_json = j.dump();
        } catch (const pe::EvaluationRefused& e) {
            out.accepted = false;
            out.refusal = std::string(pe::toString(e.reason()));
            out.message = e.what();
            out.report_json = trident::Json{{"accepted", false}, {"reason", out.refusal}, {"message", out.message}}.dump();
        }
        return out;
    }

private:
    pe::EvaluationOptions options_;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"postop_evaluation", "0.1.0",
                  "Post-operative CBCT evaluation (ITK): Mattes MI versor rigid registration to the pre-op scan, the "
                  "implant found and fitted near the plan, entry / exit / angle / depth deviation"};
    d.factories.postop_evaluation = trident::makeFactory<trident::PostopEvaluator, PostopEvaluation>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
