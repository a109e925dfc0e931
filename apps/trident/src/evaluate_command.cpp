// trident evaluate --preop DIR --postop DIR --plan PLAN.json --out DIR [--site SITE.json] [--json]
//   The post-operative evaluation (paper section 3, Table 1): both scans read by the site's volume_source,
//   measured by its postop_evaluation plugin (registration, implant found near the plan), the deviation
//   report written by its reporter with the evaluation's pictures. A refused evaluation exits 2 with the
//   reason and writes no report.
#include <fstream>
#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "trident/config/json_reader.hpp"
#include "trident/kernel/session.hpp"
#include "trident/planning/plan_file.hpp"

namespace trident::cli {

Runner addEvaluateCommand(CLI::App& app) {
    struct Options {
        std::string preop, postop, plan, out, site;
        bool json = false;
    };
    auto opt = std::make_shared<Options>();
    auto* cmd = app.add_subcommand("evaluate", "Post-operative evaluation: where the implant is in a post-op CBCT, "
                                               "against the plan (entry, exit, angle, depth)");
    cmd->add_option("--preop", opt->preop, "The pre-operative CBCT (DICOM folder) the plan was made in")->required();
    cmd->add_option("--postop", opt->postop, "The post-operative CBCT (DICOM folder)")->required();
    cmd->add_option("--plan", opt->plan, "The plan file (pre-op image frame)")->required()->check(CLI::ExistingFile);
    cmd->add_option("--out", opt->out, "Output folder: evaluation.json, the pictures and the deviation report")->required();
    cmd->add_option("--site", opt->site, "Site file choosing the volume_source, postop_evaluation and reporter plugins")
        ->check(CLI::ExistingFile);
    cmd->add_flag("--json", opt->json, "The evaluation as JSON on stdout");
    return [opt]() -> int {
        namespace fs = std::filesystem;
        const auto plan = planning::loadPlan(opt->plan);
        kernel::Session session(opt->site.empty() ? kernel::defaultSite() : kernel::loadSiteConfig(opt->site));
        const auto& roles = session.roles();
        const auto evaluator = roles.postopEvaluator();
        const Volume preop = roles.volumeSource(config::Json{{"series_uid", plan.series_uid}}.dump())->load(opt->preop);
        const Volume postop = roles.volumeSource()->load(opt->postop);
        const fs::path out(opt->out);
        fs::create_directories(out);
        const auto evaluation = evaluator->evaluate(preop, postop, plan, out);
        auto j = config::parseJson(evaluation.report_json, "post-operative evaluation report");
        if (!evaluation.accepted) {
            if (opt->json) std::cout << j.dump(2) << "\n";
            std::cerr << "trident: post-operative evaluation refused: " << evaluation.message << "\n";
            return kBadInput;
        }
        {
            std::ofstream file(out / "evaluation.json");
            file << j.dump(2) << "\n";
            if (!file) throw ConfigError((out / "evaluation.json").string(), "cannot be written");
        }
        // The deviation report of the measured implant, with the evaluation's pictures.
        Trial trial;
        trial.label = "post-op";
        trial.plan = plan;
        trial.actual_entry_mm = evaluation.actual_entry_mm;
        trial.actual_apex_mm = evaluation.actual_apex_mm;
        config::Json params{{"parameters", {{"preop", opt->preop}, {"postop", opt->postop}, {"plan", opt->plan},
                                            {"evaluation", j}}},
                            {"figures", config::Json::array()}};
        for (const auto& f : j.value("figures", config::Json::array())) {
            params["figures"].push_back({{"file", fs::absolute(out / f.get<std::string>()).string()},
                                         {"caption", f.get<std::string>()}});
        }
        roles.reporter(params.dump())->report({trial}, out);
        if (opt->json) {
            std::cout << j.dump(2) << "\n";
            return kOk;
        }
        std::cout << std::fixed << std::setprecision(3) << "post-operative evaluation of " << plan.implant.id << ":\n"
                  << "  entry " << evaluation.entry_mm << " mm, exit " << evaluation.exit_mm << " mm, angle "
                  << std::setprecision(2) << evaluation.angle_deg << " deg, depth " << std::showpos << std::setprecision(3)
                  << evaluation.depth_mm << std::noshowpos << " mm\n";
        for (const auto& w : evaluation.warnings) std::cout << "  warning: " << w << "\n";
        std::cout << "wrote " << (out / "evaluation.json").string() << ", " << (out / "report.html").string() << "\n";
        return kOk;
    };
}

}  // namespace trident::cli
