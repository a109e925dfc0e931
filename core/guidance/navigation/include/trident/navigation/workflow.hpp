#pragma once
// The workflow of one case: load image -> plan -> calibrate instrument -> register -> navigate -> verify.
// Each step's result is saved in the case folder (<step>.json) and the state in case.json, so a case can
// be closed and reopened. A step whose prerequisites are not done is refused with what is missing; redoing
// a step invalidates the steps that depend on it.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "trident/config/json_reader.hpp"

namespace trident::navigation {

enum class Step { LOAD_IMAGE, PLAN, CALIBRATE_INSTRUMENT, REGISTER, NAVIGATE, VERIFY };
inline constexpr Step kAllSteps[] = {Step::LOAD_IMAGE, Step::PLAN,     Step::CALIBRATE_INSTRUMENT,
                                     Step::REGISTER,   Step::NAVIGATE, Step::VERIFY};
const char* toString(Step s);
std::optional<Step> stepFromString(const std::string& s);
std::vector<Step> prerequisites(Step s);

class WorkflowRefused : public ConfigError {
public:
    using ConfigError::ConfigError;
};

class CaseWorkflow {
public:
    // Creates the folder and case.json when absent, otherwise reopens it (validating case.json).
    static CaseWorkflow open(const std::filesystem::path& folder);

    const std::filesystem::path& folder() const { return folder_; }
    bool done(Step s) const;
    // Steps whose prerequisites are done and which are not done themselves.
    std::vector<Step> available() const;
    // The missing prerequisites of `s` (empty when it may run).
    std::vector<Step> missing(Step s) const;
    // Saves the step's result and marks it done; throws WorkflowRefused when prerequisites are missing.
    // Dependants that were done are invalidated (their files are kept, renamed <step>.stale.json).
    void complete(Step s, const config::Json& result);
    // The saved result of a done step; throws WorkflowRefused when it is not done.
    config::Json result(Step s) const;
    // The next step in the canonical order that is not done, if any.
    std::optional<Step> next() const;

private:
    explicit CaseWorkflow(std::filesystem::path folder) : folder_(std::move(folder)) {}
    void save() const;
    std::filesystem::path folder_;
    std::vector<Step> done_;
};

}  // namespace trident::navigation
