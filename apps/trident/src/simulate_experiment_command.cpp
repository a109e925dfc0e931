// trident simulate experiment [--config F] [--trials N] [--seed S] [--budget] [--plots auto|vtk|svg]
//                            [--site SITE.json] [--json] --out DIR
//   The plan check, the registration, the post-op evaluation and the report go through the site's plugins.
#include <unistd.h>

#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "trident/experiment/experiment.hpp"
#include "trident/kernel/session.hpp"

namespace trident::cli {

Runner addSimulateExperimentCommand(CLI::App& parent) {
    struct Options {
        std::string config, out, site, plots;  // plots: empty = the reporter's own setting
        int trials = -1;
        std::int64_t seed = -1;
        bool budget = false, json = false, quiet = false;
    };
    auto opt = std::make_shared<Options>();
    auto* cmd = parent.add_subcommand("experiment", "The simulated phantom experiment (paper section 3), end to end");
    cmd->add_option("--config", opt->config, "Experiment parameters (JSON); default: the BRIEF section 5 defaults")
        ->check(CLI::ExistingFile);
    cmd->add_option("--trials", opt->trials, "Number of drilled implants")->check(CLI::Range(1, 1000));
    cmd->add_option("--seed", opt->seed, "Random seed")->check(CLI::NonNegativeNumber);
    cmd->add_option("--out", opt->out, "Output folder for report.json, report.csv, report.html")->required();
    cmd->add_flag("--budget", opt->budget, "Also run with one error source off at a time (error budget)");
    cmd->add_option("--plots", opt->plots, "Report plot renderer: auto (VTK, else SVG), vtk (VTK or fail) or svg; default: the site reporter's")
        ->check(CLI::IsMember({"auto", "vtk", "svg"}));
    cmd->add_option("--site", opt->site, "Site file choosing the planner, registration, post-op evaluation and reporter plugins")
        ->check(CLI::ExistingFile);
    cmd->add_flag("--json", opt->json, "Print report.json on stdout");
    cmd->add_flag("--quiet", opt->quiet, "No progress on stderr");
    return [opt]() -> int {
        auto config = opt->config.empty() ? experiment::ExperimentConfig{} : experiment::loadConfig(opt->config);
        if (opt->trials > 0) config.trials = opt->trials;
        if (opt->seed >= 0) config.seed = static_cast<std::uint64_t>(opt->seed);
        std::string last_stage;
        const bool tty = isatty(2);
        const auto progress = [&](const std::string& stage, int done, int total) {
            if (opt->quiet) return;
            if (tty) {
                std::cerr << "\r\033[K" << stage << " " << done << "/" << total << std::flush;
            } else if (stage != last_stage || done == total) {
                std::cerr << stage << " " << done << "/" << total << "\n";
            }
            last_stage = stage;
        };
        kernel::Session session(opt->site.empty() ? kernel::defaultSite() : kernel::loadSiteConfig(opt->site));
        std::vector<experiment::BudgetLine> budget;
        experiment::ExperimentResult result;
        const auto logs = std::filesystem::path(opt->out) / "logs";
        if (opt->budget) {
            budget = experiment::runBudget(config, progress, logs, &session.roles());
            result = budget.front().result;
        } else {
            result = experiment::runExperiment(config, progress, logs, &session.roles());
        }
        if (!opt->quiet && tty) std::cerr << "\n";
        const auto written = experiment::writeReport(result, budget, opt->out, session.roles(), opt->plots);
        if (opt->json) {
            auto j = experiment::toJson(result);
            std::cout << j.dump(2) << "\n";
            return kOk;
        }
        const auto line = [](const char* name, const experiment::Stats& s, const char* unit) {
            std::cout << "  " << std::left << std::setw(7) << name << std::right << std::fixed << std::setprecision(3)
                      << s.mean << " ± " << s.std << " " << unit << " (max " << s.max << ")\n";
        };
        std::cout << result.trials.size() << " trials in " << std::fixed << std::setprecision(1) << result.seconds
                  << " s\n";
        line("entry", result.entry, "mm");
        line("exit", result.exit, "mm");
        line("angle", result.angle, "deg");
        line("depth", result.depth, "mm");
        for (const auto& b : budget) {
            std::cout << "  budget: " << b.source << ": entry " << std::setprecision(3) << b.result.entry.mean
                      << " mm, exit " << b.result.exit.mean << " mm, angle " << b.result.angle.mean << " deg\n";
        }
        const auto plots = written.value("plots", config::Json::object());
        std::cout << "plots: " << plots.value("renderer", "none") << " (" << plots.value("reason", "") << ")\n";
        std::cout << "report: " << (std::filesystem::path(opt->out) / "report.html").string() << "\n";
        return kOk;
    };
}

}  // namespace trident::cli
