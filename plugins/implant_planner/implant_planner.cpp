// implant_planner: core/patient/planning's safety checks as a Planner.
//
// params: {"anatomy": "anatomy.json" | {...},    optional; a file (relative to the site's folder) or the
//                                                 anatomy itself (trident/planning/anatomy.hpp)
//          "margins": {"nerve_mm": 2.0, ...}}     optional; see trident/planning/plan.hpp
#include "trident/planning/plan.hpp"
#include "trident/sdk/sdk.hpp"

namespace {

class ImplantPlanner final : public trident::Planner {
public:
    void configure(const trident::PluginConfig& config) override {
        const trident::PluginParams params(config);
        const auto& root = params.root();
        root.expectObject({"anatomy", "margins"});
        margins_ = {};
        if (const auto m = root.optionalChild("margins")) margins_ = trident::planning::readMargins(*m);
        anatomy_ = {};
        if (root.has("anatomy") && root.node().at("anatomy").is_object()) {
            anatomy_ = trident::planning::readAnatomy(root.child("anatomy"));
        } else if (const auto path = params.optionalPath("anatomy")) {
            try {
                anatomy_ = trident::planning::loadAnatomy(*path);
            } catch (const trident::ConfigError& e) {
                root.fail("anatomy", e.what());
            }
        }
    }

    trident::ImplantPlan check(const trident::Volume& volume, trident::ImplantPlan plan) override {
        return trident::planning::checkPlan(volume, std::move(plan), anatomy_, margins_);
    }

private:
    trident::planning::Anatomy anatomy_;
    trident::planning::SafetyMargins margins_;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"implant_planner", "0.1.0",
                  "Implant plan safety checks: nerve canal, teeth, implants, bone coverage (HU)"};
    d.factories.planner = trident::makeFactory<trident::Planner, ImplantPlanner>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
