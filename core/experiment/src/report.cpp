#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "trident/deviation/report.hpp"
#include "trident/experiment/experiment.hpp"

namespace trident::experiment {

namespace {

std::string num(double v, int digits = 3) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(digits) << v;
    return s.str();
}

config::Json statsJson(const Stats& s) { return {{"mean", s.mean}, {"std", s.std}, {"max", s.max}, {"n", s.n}}; }

std::string meanStd(const Stats& s, int digits) { return num(s.mean, digits) + " ± " + num(s.std, digits); }

}  // namespace

std::vector<deviation::TrialRecord> trialRecords(const ExperimentResult& r) {
    std::vector<deviation::TrialRecord> out;
    for (const auto& t : r.trials) {
        out.push_back(deviation::makeTrialRecord("trial " + std::to_string(t.index + 1), t.planned_entry,
                                                 t.planned_apex, t.actual_entry, t.actual_apex));
    }
    return out;
}

config::Json toJson(const ExperimentResult& r) {
    config::Json trials = config::Json::array();
    for (const auto& t : r.trials) {
        trials.push_back({{"trial", t.index + 1},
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
                          {"completed", t.completed}});
    }
    return {{"trials", trials},
            {"summary",
             {{"entry_mm", statsJson(r.entry)},
              {"exit_mm", statsJson(r.exit)},
              {"angle_deg", statsJson(r.angle)},
              {"depth_mm", statsJson(r.depth)}}},
            {"parameters", toJson(r.config)},
            {"steps", r.steps},
            {"seconds", r.seconds}};
}

void writeReport(const ExperimentResult& r, const std::vector<BudgetLine>& budget, const std::filesystem::path& out,
                 const deviation::ReportPlots& plots) {
    std::filesystem::create_directories(out);
    const auto recs = trialRecords(r);
    auto j = toJson(r);
    const auto deviation_json = deviation::reportJson(recs, {}, plots);
    j["reference"] = deviation_json["reference"];
    j["plots"] = deviation_json["plots"];
    deviation::writeFigures(plots, out);
    if (!budget.empty()) {
        config::Json b = config::Json::array();
        for (const auto& line : budget) {
            b.push_back({{"source", line.source},
                         {"entry_mm", statsJson(line.result.entry)},
                         {"exit_mm", statsJson(line.result.exit)},
                         {"angle_deg", statsJson(line.result.angle)}});
        }
        j["budget"] = b;
    }
    {
        std::ofstream f(out / "report.json");
        f << j.dump(2) << "\n";
        if (!f) throw Error((out / "report.json").string() + ": cannot be written");
    }
    {
        std::ofstream f(out / "report.csv");
        f << deviation::reportCsv(recs);
        if (!f) throw Error((out / "report.csv").string() + ": cannot be written");
    }
    auto html = deviation::reportHtml(recs, toJson(r.config), "Trident simulated phantom experiment", plots);
    html.addHeading("Table 2 layout: comparison of implant methods (means)");
    std::vector<std::vector<std::string>> t2 = {{"Manual operation [11]", "1.67", "2.51", "7.69"},
                                                {"Block et al. [24]", "1.37", "1.56", "3.62"},
                                                {"Tahmaseb et al. [25]", "1.45", "2.99", "4.00"},
                                                {"Stefanelli et al. [26]", "0.71", "1.00", "2.26"},
                                                {"Bi et al. 2022 (paper)", "0.55", "0.88", "2.23"},
                                                {"Trident, simulated (this run)", num(r.entry.mean, 2),
                                                 num(r.exit.mean, 2), num(r.angle.mean, 2)}};
    html.addTable("Entry / exit deviation (mm) and angle deviation (degrees); the literature rows are the paper's Table 2",
                  {"Method", "Entry (mm)", "Exit (mm)", "Angle (°)"}, t2);
    if (!budget.empty()) {
        std::vector<std::vector<std::string>> rows;
        for (const auto& line : budget) {
            rows.push_back({line.source, meanStd(line.result.entry, 3), meanStd(line.result.exit, 3),
                            meanStd(line.result.angle, 2)});
        }
        html.addHeading("Error budget");
        html.addTable("The same trials with one error source switched off at a time (mean ± std)",
                      {"Configuration", "Entry (mm)", "Exit (mm)", "Angle (°)"}, rows);
    }
    html.addHeading("Pipeline steps");
    std::vector<std::vector<std::string>> steps;
    for (const auto& [name, value] : r.steps.items()) steps.push_back({name, value.dump()});
    html.addTable("What each step of the pipeline measured in this run", {"Step", "Result"}, steps);
    std::vector<std::vector<std::string>> tracking;
    for (const auto& t : r.trials) {
        tracking.push_back({std::to_string(t.index + 1), std::to_string(t.frames), std::to_string(t.degraded_frames),
                            std::to_string(t.invalid_frames), std::to_string(t.blocked_frames),
                            num(t.registration_fre_mm), num(t.predicted_tre_mm), num(t.true_tre_mm),
                            t.completed ? "yes" : "no"});
    }
    html.addTable("Navigation per trial",
                  {"Trial", "Frames", "Degraded", "Invalid", "Camera blocked", "Registration FRE (mm)",
                   "Predicted TRE at apex (mm)", "True TRE at apex (mm)", "Reached the apex"},
                  tracking);
    html.addParagraph("Run time " + num(r.seconds, 1) + " s.");
    html.write(out / "report.html");
}

}  // namespace trident::experiment
