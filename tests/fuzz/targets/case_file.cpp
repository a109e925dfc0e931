// Case folders (core/guidance/navigation workflow.cpp, case_setup.cpp): case.json as `trident case` reopens it, and
// the same JSON checked as the result of every step (what `trident case record` checks before it records).
// The step files load_image.json and plan.json exist, the others do not.
#include "fuzz_support.hpp"
#include "trident/navigation/case_setup.hpp"
#include "trident/navigation/workflow.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace nav = trident::navigation;
    const auto text = trident::fuzz::asText(data, size);
    const auto dir = trident::fuzz::TempDir::path() / "case";
    trident::fuzz::writeFile("case/load_image.json", "{}");
    trident::fuzz::writeFile("case/plan.json", "{}");
    trident::fuzz::writeFile("case/case.json", text);
    trident::fuzz::refusalsOnly([&] {
        const auto wf = nav::CaseWorkflow::open(dir);
        (void)wf.next();
        (void)wf.available();
    });
    trident::config::Json json;
    try {
        json = trident::config::parseJson(text, "result.json");
    } catch (const trident::Error&) {
        return 0;
    }
    for (nav::Step step : nav::kAllSteps)
        trident::fuzz::refusalsOnly([&] { nav::checkStepResult(step, json, "result.json"); });
    return 0;
}
