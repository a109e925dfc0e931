// Planning files (core/patient/planning): the plan, the anatomy (nerve canal, teeth) and the implant library, each
// tried on the same JSON.
#include "fuzz_support.hpp"
#include "trident/planning/anatomy.hpp"
#include "trident/planning/implant_library.hpp"
#include "trident/planning/plan_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace planning = trident::planning;
    trident::config::Json json;
    try {
        json = trident::config::parseJson(trident::fuzz::asText(data, size), "plan.json");
    } catch (const trident::Error&) {
        return 0;
    }
    const trident::config::JsonReader root(json, "plan.json");
    trident::fuzz::refusalsOnly([&] { (void)planning::planToJson(planning::readPlan(root)).dump(); });
    trident::fuzz::refusalsOnly([&] { (void)planning::readAnatomy(root); });
    trident::fuzz::refusalsOnly([&] { (void)planning::readImplantLibrary(root); });
    return 0;
}
