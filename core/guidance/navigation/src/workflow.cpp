#include "trident/navigation/workflow.hpp"

#include <algorithm>
#include <fstream>

namespace trident::navigation {

const char* toString(Step s) {
    switch (s) {
        case Step::LOAD_IMAGE: return "load_image";
        case Step::PLAN: return "plan";
        case Step::CALIBRATE_INSTRUMENT: return "calibrate_instrument";
        case Step::REGISTER: return "register";
        case Step::NAVIGATE: return "navigate";
        case Step::VERIFY: return "verify";
    }
    return "unknown";
}

std::optional<Step> stepFromString(const std::string& s) {
    for (Step step : kAllSteps) {
        if (s == toString(step)) return step;
    }
    return std::nullopt;
}

std::vector<Step> prerequisites(Step s) {
    switch (s) {
        case Step::LOAD_IMAGE: return {};
        case Step::PLAN: return {Step::LOAD_IMAGE};
        case Step::CALIBRATE_INSTRUMENT: return {};
        case Step::REGISTER: return {Step::LOAD_IMAGE, Step::CALIBRATE_INSTRUMENT};
        case Step::NAVIGATE: return {Step::PLAN, Step::CALIBRATE_INSTRUMENT, Step::REGISTER};
        case Step::VERIFY: return {Step::NAVIGATE};
    }
    return {};
}

namespace {

std::filesystem::path caseFile(const std::filesystem::path& folder) { return folder / "case.json"; }
std::filesystem::path stepFile(const std::filesystem::path& folder, Step s) {
    return folder / (std::string(toString(s)) + ".json");
}

// Steps that (transitively) depend on `s`.
std::vector<Step> dependants(Step s) {
    std::vector<Step> out;
    bool grew = true;
    while (grew) {
        grew = false;
        for (Step d : kAllSteps) {
            if (std::find(out.begin(), out.end(), d) != out.end()) continue;
            for (Step p : prerequisites(d)) {
                if (p == s || std::find(out.begin(), out.end(), p) != out.end()) {
                    out.push_back(d);
                    grew = true;
                    break;
                }
            }
        }
    }
    return out;
}

}  // namespace

CaseWorkflow CaseWorkflow::open(const std::filesystem::path& folder) {
    CaseWorkflow w(folder);
    if (!std::filesystem::exists(caseFile(folder))) {
        std::filesystem::create_directories(folder);
        w.save();
        return w;
    }
    const auto json = config::readJsonFile(caseFile(folder));
    const config::JsonReader root(json, caseFile(folder).string());
    root.expectObject({"done"});
    const auto& done = root.array("done");
    for (std::size_t i = 0; i < done.size(); ++i) {
        const auto s = stepFromString(done[i].asString());
        if (!s) done[i].failHere("unknown step '" + done[i].asString() + "'");
        if (!std::filesystem::exists(stepFile(folder, *s)))
            done[i].failHere(std::string("step ") + toString(*s) + " is marked done but " +
                                 stepFile(folder, *s).filename().string() + " is missing");
        w.done_.push_back(*s);
    }
    return w;
}

bool CaseWorkflow::done(Step s) const { return std::find(done_.begin(), done_.end(), s) != done_.end(); }

std::vector<Step> CaseWorkflow::missing(Step s) const {
    std::vector<Step> out;
    for (Step p : prerequisites(s)) {
        if (!done(p)) out.push_back(p);
    }
    return out;
}

std::vector<Step> CaseWorkflow::available() const {
    std::vector<Step> out;
    for (Step s : kAllSteps) {
        if (!done(s) && missing(s).empty()) out.push_back(s);
    }
    return out;
}

std::optional<Step> CaseWorkflow::next() const {
    for (Step s : kAllSteps) {
        if (!done(s)) return s;
    }
    return std::nullopt;
}

void CaseWorkflow::complete(Step s, const config::Json& result) {
    const auto lacking = missing(s);
    if (!lacking.empty()) {
        std::string list;
        for (Step p : lacking) list += (list.empty() ? "" : ", ") + std::string(toString(p));
        throw WorkflowRefused(folder_.string(), std::string("cannot ") + toString(s) + " yet: first " + list);
    }
    for (Step d : dependants(s)) {
        if (!done(d)) continue;
        std::filesystem::rename(stepFile(folder_, d),
                                folder_ / (std::string(toString(d)) + ".stale.json"));
        done_.erase(std::find(done_.begin(), done_.end(), d));
    }
    const auto file = stepFile(folder_, s);
    const auto tmp = std::filesystem::path(file.string() + ".tmp");
    {
        std::ofstream out(tmp);
        out << result.dump(2) << "\n";
        if (!out) throw ConfigError(tmp.string(), "cannot write the step result");
    }
    std::filesystem::rename(tmp, file);  // a reader never sees half a file
    if (!done(s)) done_.push_back(s);
    save();
}

config::Json CaseWorkflow::result(Step s) const {
    if (!done(s)) throw WorkflowRefused(folder_.string(), std::string("step ") + toString(s) + " is not done");
    return config::readJsonFile(stepFile(folder_, s));
}

void CaseWorkflow::save() const {
    config::Json done = config::Json::array();
    for (Step s : kAllSteps) {
        if (this->done(s)) done.push_back(toString(s));
    }
    const auto tmp = std::filesystem::path(caseFile(folder_).string() + ".tmp");
    {
        std::ofstream out(tmp);
        out << config::Json{{"done", done}}.dump(2) << "\n";
        if (!out) throw ConfigError(tmp.string(), "cannot write the case state");
    }
    std::filesystem::rename(tmp, caseFile(folder_));
}

}  // namespace trident::navigation
