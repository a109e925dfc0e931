#pragma once
// What navigation needs from a case folder, read from the results its steps saved (workflow.hpp):
//   plan                  {"plan": <plan file>, "anatomy": <anatomy file> (optional)}
//   calibrate_instrument  <instrument model file> (what `trident calibrate axis|drill --out` writes)
//   register              what `trident register --json` prints (transform reference -> image)
//   load_image            what `trident dicom info --json` prints
//   navigate              {"session_log": path, "frames", "valid_frames", "degraded_frames", "invalid_frames"}
//   verify                what `trident report --json` prints
// Each result is checked before it is recorded; errors name the source and the JSON path.
#include <string>

#include "trident/config/json_reader.hpp"
#include "trident/navigation/navigator.hpp"
#include "trident/navigation/workflow.hpp"
#include "trident/sdk/planner.hpp"

namespace trident::navigation {

struct CaseSetup {
    ImplantPlan plan;
    InstrumentModel instrument;
    RigidTransform reference_to_image;
    NavigatorOptions options;  // nerve canal from the plan's anatomy, implant radius from the plan

    Navigator makeNavigator(kernel::EventBus* events = nullptr) const;
};

// Throws ConfigError (naming `source` and the JSON path) when `result` is not a valid result of `step`.
void checkStepResult(Step step, const config::Json& result, const std::string& source);

// Reads plan, instrument and registration of a case; throws WorkflowRefused naming the missing steps.
CaseSetup loadCaseSetup(const CaseWorkflow& workflow);

}  // namespace trident::navigation
