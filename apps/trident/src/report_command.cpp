// trident report --plan P.json --actual A.json --out DIR [--label L] [--plots auto|vtk|svg] [--json]
// trident report --trials T.json --out DIR [--plots auto|vtk|svg] [--site SITE.json] [--json]
//   The trials are read here; the deviations are computed and the report written by the site's reporter
//   (default: deviation_report), which is given the series' parameters and --plots.
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "trident/deviation/deviation.hpp"
#include "trident/deviation/input.hpp"
#include "trident/kernel/session.hpp"

namespace trident::cli {

Runner addReportCommand(CLI::App& app) {
    struct Options {
        std::string plan, actual, trials, out, label, site, plots = "auto";
        bool json = false;
    };
    auto opt = std::make_shared<Options>();
    auto* cmd = app.add_subcommand("report", "Deviation report: entry, exit, angle (paper Fig. 9c, Table 1)");
    cmd->footer(
        "The actual file gives {\"entry\": [x,y,z], \"apex\": [x,y,z]}, {\"borehole_points\": [[x,y,z], ...]} or "
        "{\"tip_path\": [[x,y,z], ...]} (points are fitted by PCA). The trials file gives {\"trials\": [{\"label\", "
        "\"plan\": {...} or a plan file, \"actual\": {...} or a file}], \"parameters\": {...}}. Writes "
        "DIR/report.json, report.csv and report.html (self-contained). --plots auto renders the plots with VTK "
        "(off-screen, on DISPLAY or a private Xvfb when there is none) and falls back to SVG with the reason; "
        "report.json's \"plots\" and the page say which renderer drew them.");
    auto* plan = cmd->add_option("--plan", opt->plan, "Plan JSON (entry_mm / apex_mm, image frame)");
    auto* actual = cmd->add_option("--actual", opt->actual, "Actual axis JSON: endpoints, borehole points or tip path");
    auto* trials = cmd->add_option("--trials", opt->trials, "Series file of trials");
    cmd->add_option("--label", opt->label, "Trial label (with --plan / --actual)")->needs(plan);
    cmd->add_option("--out", opt->out, "Output folder")->required();
    cmd->add_option("--plots", opt->plots, "Plot renderer: auto (VTK, else SVG), vtk (VTK or fail) or svg")
        ->check(CLI::IsMember({"auto", "vtk", "svg"}));
    cmd->add_option("--site", opt->site, "Site file choosing the reporter plugin")->check(CLI::ExistingFile);
    cmd->add_flag("--json", opt->json, "report.json's content on stdout");
    plan->needs(actual);
    actual->needs(plan);
    trials->excludes(plan)->excludes(actual);
    return [opt]() -> int {
        namespace dv = deviation;
        if (opt->trials.empty() && opt->plan.empty()) {
            std::cerr << "trident report: give --plan and --actual, or --trials\n";
            return kBadInput;
        }
        dv::TrialSeries series;
        if (!opt->trials.empty()) {
            series = dv::loadTrialSeries(opt->trials);
        } else {
            const auto plan_axis = dv::loadPlanAxis(opt->plan);
            const auto actual_axis = dv::loadActualAxis(opt->actual, plan_axis);
            const std::string label = !opt->label.empty()          ? opt->label
                                      : !actual_axis.label.empty() ? actual_axis.label
                                                                   : "trial 1";
            series.trials.push_back(dv::makeTrialRecord(label, plan_axis, actual_axis));
            series.parameters = {{"plan", opt->plan}, {"actual", opt->actual}};
        }
        std::vector<Trial> trials;
        for (const auto& t : series.trials) {
            Trial trial;
            trial.label = t.label;
            trial.plan.entry_mm = t.planned_entry;
            trial.plan.apex_mm = t.planned_apex;
            trial.plan.implant.diameter_mm = t.implant_diameter_mm;
            trial.actual_entry_mm = t.actual_entry;
            trial.actual_apex_mm = t.actual_apex;
            trial.actual_points_mm = t.points;
            trials.push_back(std::move(trial));
        }
        kernel::Session session(opt->site.empty() ? kernel::defaultSite() : kernel::loadSiteConfig(opt->site));
        const config::Json params{{"parameters", series.parameters}, {"plots", opt->plots}};
        const auto deviations = session.roles().reporter(params.dump())->report(trials, opt->out);
        const std::filesystem::path out(opt->out);
        const auto written = config::readJsonFile(out / "report.json");
        if (opt->json) {
            std::cout << written.dump(2) << "\n";
            return kOk;
        }
        std::printf("%-16s %10s %10s %10s %10s\n", "trial", "entry mm", "exit mm", "angle deg", "depth mm");
        std::vector<dv::Deviation> all;
        for (const auto& d : deviations) {
            all.push_back({d.entry_mm, d.exit_mm, d.angle_deg, d.depth_mm});
            std::printf("%-16s %10.3f %10.3f %10.2f %+10.3f\n", d.label.c_str(), d.entry_mm, d.exit_mm, d.angle_deg,
                        d.depth_mm);
        }
        if (all.size() > 1) {
            const auto s = dv::summarize(all);
            std::printf("%-16s %10.3f %10.3f %10.2f %+10.3f\n", "mean", s.entry.mean, s.exit.mean, s.angle.mean,
                        s.depth.mean);
            std::printf("%-16s %10.3f %10.3f %10.2f %10.3f\n", "std (n-1)", s.entry.std, s.exit.std, s.angle.std,
                        s.depth.std);
            std::printf("%-16s %10.3f %10.3f %10.2f %+10.3f\n", "worst", s.entry.max, s.exit.max, s.angle.max,
                        s.depth.max);
        }
        const auto plots = written.value("plots", config::Json::object());
        std::cout << "plots: " << plots.value("renderer", "?") << " (" << plots.value("reason", "") << ")\n";
        std::cout << "wrote " << (out / "report.json").string() << ", " << (out / "report.csv").string() << ", "
                  << (out / "report.html").string();
        for (const auto& f : plots.value("files", config::Json::array())) {
            if (f.is_string()) std::cout << ", " << (out / f.get<std::string>()).string();
        }
        std::cout << "\n";
        std::cout.flush();
        return kOk;
    };
}

}  // namespace trident::cli
