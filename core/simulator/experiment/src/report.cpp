#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "trident/experiment/experiment.hpp"
#include "trident/kernel/roles.hpp"
#include "trident/sdk/reporter.hpp"

namespace trident::experiment {

namespace {

std::string num(double v, int digits = 3) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(digits) << v;
    return s.str();
}

config::Json statsJson(const Stats& s) { return {{"mean", s.mean}, {"std", s.std}, {"max", s.max}, {"n", s.n}}; }

std::string meanStd(const Stats& s, int digits) { return num(s.mean, digits) + " ± " + num(s.std, digits); }

// The budget line of the measurement itself: |measured - true| of each deviation, not a run with a source off.
constexpr const char* kMeasurementLine = "measurement (post-op CBCT vs true path, |difference|)";

}  // namespace

config::Json toJson(const ExperimentResult& r) {
    config::Json trials = config::Json::array();
    for (const auto& t : r.trials) {
        config::Json reg = {{"method", t.registration},
                            {"fre_mm", t.registration_fre_mm},
                            {"predicted_tre_mm", t.predicted_tre_mm},
                            {"true_tre_mm", t.true_tre_mm},
                            {"seconds", t.registration_seconds}};
        if (t.registration == "trace") {
            reg["surface_rms_mm"] = t.surface_rms_mm.value_or(0.0);
            reg["points_used"] = t.points_used;
            reg["points_rejected"] = t.points_rejected;
            reg["tracker_noise_mm"] = t.tracker_noise_mm;
        }
        config::Json trial = {{"trial", t.index + 1},
                          {"entry_mm", t.entry_mm},
                          {"exit_mm", t.exit_mm},
                          {"angle_deg", t.angle_deg},
                          {"depth_mm", t.depth_mm},
                          {"lateral_exit_mm", t.lateral_exit_mm},
                          {"registration_fre_mm", t.registration_fre_mm},
                          {"predicted_tre_mm", t.predicted_tre_mm},
                          {"true_tre_mm", t.true_tre_mm},
                          {"frames", t.frames},
                          {"degraded_frames", t.degraded_frames},
                          {"invalid_frames", t.invalid_frames},
                          {"blocked_frames", t.blocked_frames},
                          {"completed", t.completed},
                          {"registration", reg}};
        if (t.measured) {
            const auto& m = *t.measured;
            config::Json mj = {{"accepted", m.accepted}, {"seconds", m.seconds}};
            if (m.accepted) {
                mj["entry_mm"] = m.entry_mm;
                mj["exit_mm"] = m.exit_mm;
                mj["angle_deg"] = m.angle_deg;
                mj["depth_mm"] = m.depth_mm;
                mj["against_postop_truth"] = {{"registration_error_mm", m.registration_error_mm},
                                              {"entry_error_mm", m.entry_error_mm},
                                              {"apex_error_mm", m.apex_error_mm}};
                // measured - true
                mj["difference"] = {{"entry_mm", m.entry_mm - t.entry_mm},
                                    {"exit_mm", m.exit_mm - t.exit_mm},
                                    {"angle_deg", m.angle_deg - t.angle_deg},
                                    {"depth_mm", m.depth_mm - t.depth_mm}};
            } else {
                mj["reason"] = m.refusal;
                mj["message"] = m.message;
            }
            trial["measured"] = mj;
        }
        trials.push_back(trial);
    }
    config::Json j = {{"trials", trials},
                      {"summary",
                       {{"entry_mm", statsJson(r.entry)},
                        {"exit_mm", statsJson(r.exit)},
                        {"angle_deg", statsJson(r.angle)},
                        {"depth_mm", statsJson(r.depth)}}},
                      {"parameters", toJson(r.config)},
                      {"steps", r.steps},
                      {"seconds", r.seconds}};
    // The summary is from the true drilled path; "measured" is what the post-op CBCT evaluation gave.
    j["summary"]["source"] = "true drilled path";
    if (r.measurement) {
        const auto& m = *r.measurement;
        j["measured"] = {{"source", "post-op CBCT through the site's post-op evaluator"},
                         {"entry_mm", statsJson(m.entry)},
                         {"exit_mm", statsJson(m.exit)},
                         {"angle_deg", statsJson(m.angle)},
                         {"refused", m.refused},
                         {"error", {{"entry_mm", statsJson(m.entry_error)},
                                    {"exit_mm", statsJson(m.exit_error)},
                                    {"angle_deg", statsJson(m.angle_error)}}}};
    }
    return j;
}

namespace {

config::Json tableSection(const std::string& heading, const std::string& caption, const std::vector<std::string>& columns,
                          const std::vector<std::vector<std::string>>& rows) {
    config::Json s = {{"caption", caption}, {"columns", columns}, {"rows", rows}};
    if (!heading.empty()) s["heading"] = heading;
    return s;
}

// The report's HTML sections after the deviation plots: the paper's Table 2, the error budget, the pipeline's
// steps, navigation per trial and the post-op measurement.
config::Json htmlSections(const ExperimentResult& r, const std::vector<BudgetLine>& budget) {
    config::Json sections = config::Json::array();
    const std::vector<std::vector<std::string>> t2 = {{"Manual operation [11]", "1.67", "2.51", "7.69"},
                                                      {"Block et al. [24]", "1.37", "1.56", "3.62"},
                                                      {"Tahmaseb et al. [25]", "1.45", "2.99", "4.00"},
                                                      {"Stefanelli et al. [26]", "0.71", "1.00", "2.26"},
                                                      {"Bi et al. 2022 (paper)", "0.55", "0.88", "2.23"},
                                                      {"Trident, simulated (this run)", num(r.entry.mean, 2),
                                                       num(r.exit.mean, 2), num(r.angle.mean, 2)}};
    sections.push_back(tableSection(
        "Table 2 layout: comparison of implant methods (means)",
        "Entry / exit deviation (mm) and angle deviation (degrees); the literature rows are the paper's Table 2",
        {"Method", "Entry (mm)", "Exit (mm)", "Angle (°)"}, t2));
    if (!budget.empty()) {
        std::vector<std::vector<std::string>> rows;
        for (const auto& line : budget) {
            rows.push_back({line.source, meanStd(line.result.entry, 3), meanStd(line.result.exit, 3),
                            meanStd(line.result.angle, 2)});
        }
        if (const auto& m = budget.front().result.measurement) {
            rows.push_back({kMeasurementLine, meanStd(m->entry_error, 3), meanStd(m->exit_error, 3),
                            meanStd(m->angle_error, 2)});
        }
        sections.push_back(tableSection("Error budget", "The same trials with one error source switched off at a time (mean ± std)",
                                        {"Configuration", "Entry (mm)", "Exit (mm)", "Angle (°)"}, rows));
    }
    std::vector<std::vector<std::string>> steps;
    for (const auto& [name, value] : r.steps.items()) steps.push_back({name, value.dump()});
    sections.push_back(tableSection("Pipeline steps", "What each step of the pipeline measured in this run",
                                    {"Step", "Result"}, steps));
    std::vector<std::vector<std::string>> tracking;
    for (const auto& t : r.trials) {
        tracking.push_back({std::to_string(t.index + 1), std::to_string(t.frames), std::to_string(t.degraded_frames),
                            std::to_string(t.invalid_frames), std::to_string(t.blocked_frames),
                            t.registration, num(t.registration_fre_mm), num(t.predicted_tre_mm), num(t.true_tre_mm),
                            t.completed ? "yes" : "no"});
    }
    sections.push_back(tableSection("", "Navigation per trial",
                                    {"Trial", "Frames", "Degraded", "Invalid", "Camera blocked", "Registration",
                                     "Registration FRE / surface RMS (mm)", "Predicted TRE at apex (mm)",
                                     "True TRE at apex (mm)", "Reached the apex"},
                                    tracking));
    if (r.measurement) {
        std::vector<std::vector<std::string>> rows;
        for (const auto& t : r.trials) {
            if (!t.measured) continue;
            const auto& m = *t.measured;
            if (!m.accepted) {
                rows.push_back({std::to_string(t.index + 1), num(t.entry_mm), num(t.exit_mm), num(t.angle_deg, 2),
                                "refused: " + m.refusal, m.message, ""});
                continue;
            }
            rows.push_back({std::to_string(t.index + 1), num(t.entry_mm), num(t.exit_mm), num(t.angle_deg, 2),
                            num(m.entry_mm), num(m.exit_mm), num(m.angle_deg, 2)});
        }
        const auto& m = *r.measurement;
        rows.push_back({"mean ± std", meanStd(r.entry, 3), meanStd(r.exit, 3), meanStd(r.angle, 2),
                        meanStd(m.entry, 3), meanStd(m.exit, 3), meanStd(m.angle, 2)});
        sections.push_back(tableSection(
            "Measured from the post-operative CBCT",
            "The deviations from the true drilled path and as measured from a post-op CBCT of the drilled phantom (the "
            "paper's method); " + std::to_string(m.refused) + " evaluation(s) refused",
            {"Trial", "True entry (mm)", "True exit (mm)", "True angle (°)", "Measured entry (mm)", "Measured exit (mm)",
             "Measured angle (°)"},
            rows));
    }
    sections.push_back({{"paragraph", "Run time " + num(r.seconds, 1) + " s."}});
    return sections;
}

}  // namespace

config::Json writeReport(const ExperimentResult& r, const std::vector<BudgetLine>& budget,
                         const std::filesystem::path& out, const kernel::PatientRoles& roles,
                         const std::string& plots) {
    auto j = toJson(r);
    if (!budget.empty()) {
        config::Json b = config::Json::array();
        for (const auto& line : budget) {
            b.push_back({{"source", line.source},
                         {"entry_mm", statsJson(line.result.entry)},
                         {"exit_mm", statsJson(line.result.exit)},
                         {"angle_deg", statsJson(line.result.angle)}});
        }
        if (const auto& m = budget.front().result.measurement) {
            b.push_back({{"source", kMeasurementLine},
                         {"entry_mm", statsJson(m->entry_error)},
                         {"exit_mm", statsJson(m->exit_error)},
                         {"angle_deg", statsJson(m->angle_error)}});
        }
        j["budget"] = b;
    }
    std::vector<Trial> trials;
    for (const auto& t : r.trials) {
        Trial trial;
        trial.label = "trial " + std::to_string(t.index + 1);
        trial.plan.entry_mm = t.planned_entry;
        trial.plan.apex_mm = t.planned_apex;
        trial.actual_entry_mm = t.actual_entry;
        trial.actual_apex_mm = t.actual_apex;
        trials.push_back(std::move(trial));
    }
    // The experiment's own fields replace the reporter's of the same name; the reporter adds its
    // "reference" and "plots".
    config::Json overrides = {{"title", "Trident simulated phantom experiment"},
                              {"parameters", toJson(r.config)},
                              {"json", j},
                              {"sections", htmlSections(r, budget)}};
    if (!plots.empty()) overrides["plots"] = plots;
    std::filesystem::create_directories(out);
    roles.reporter(overrides.dump())->report(trials, out);
    std::ifstream in(out / "report.json");
    auto written = config::Json::parse(in, nullptr, false);
    if (written.is_discarded() || !written.is_object())
        throw Error((out / "report.json").string() + ": the site's reporter wrote no JSON report");
    return written;
}

}  // namespace trident::experiment
