// trident case status DIR [--json]
// trident case record DIR STEP FILE [--anatomy A.json]
// trident case register DIR --image-points A.csv --tracker-points B.csv [--site SITE.json] [--method PLUGIN]
//                           [--ordered] [--target x,y,z ...]
// trident case register DIR --trace TRACE.csv [--volume DICOM_DIR] [--image-points A.csv --tracker-points B.csv] ...
//   registers through the site's registration method (as `trident register`; with --trace the first method
//   that takes a trace, matched to --volume or else the case's loaded image) and records the step when the
//   registration is accepted; a refusal is never recorded.
//   drives a case's workflow from the command line: each step's result is the JSON another command wrote
//   (see navigation/case_setup.hpp); recording a step invalidates the steps that depend on it.
#include <iostream>

#include "commands.hpp"
#include "trident/config/json_reader.hpp"
#include "trident/kernel/session.hpp"
#include "trident/registration/point_io.hpp"
#include "trident/navigation/case_setup.hpp"
#include "trident/navigation/workflow.hpp"

namespace trident::cli {
namespace {

namespace nav = navigation;

std::string stepList() {
    std::string s;
    for (nav::Step step : nav::kAllSteps) s += (s.empty() ? "" : ", ") + std::string(nav::toString(step));
    return s;
}

config::Json statusJson(const nav::CaseWorkflow& wf) {
    config::Json j{{"case", wf.folder().string()}, {"steps", config::Json::array()}};
    for (nav::Step s : nav::kAllSteps) {
        config::Json missing = config::Json::array();
        for (nav::Step m : wf.missing(s)) missing.push_back(nav::toString(m));
        const bool done = wf.done(s);
        j["steps"].push_back({{"step", nav::toString(s)},
                              {"state", done ? "done" : (missing.empty() ? "available" : "waiting")},
                              {"waiting_for", missing}});
    }
    const auto next = wf.next();
    j["next"] = next ? config::Json(nav::toString(*next)) : config::Json(nullptr);
    return j;
}

void printStatus(const config::Json& j) {
    std::cout << "case " << j.at("case").get<std::string>() << "\n";
    for (const auto& s : j.at("steps")) {
        std::cout << "  " << s.at("step").get<std::string>() << ": " << s.at("state").get<std::string>();
        if (!s.at("waiting_for").empty()) {
            std::cout << " (needs";
            for (const auto& m : s.at("waiting_for")) std::cout << " " << m.get<std::string>();
            std::cout << ")";
        }
        std::cout << "\n";
    }
    std::cout << "  next: " << (j.at("next").is_null() ? "none, the case is complete" : j.at("next").get<std::string>())
              << "\n";
}

}  // namespace

Runner addCaseCommand(CLI::App& app) {
    struct Options {
        std::string dir, step, file, anatomy, site, method, image, tracker, trace, volume;
        std::vector<std::string> targets;
        bool json = false, ordered = false;
    };
    auto opt = std::make_shared<Options>();
    auto* cmd = app.add_subcommand("case", "A case's workflow: load image, plan, calibrate, register, navigate, verify");
    cmd->require_subcommand(1);
    auto* status = cmd->add_subcommand("status", "What is done, what may run next and what each step waits for");
    status->add_option("DIR", opt->dir, "Case folder (created when absent)")->required();
    status->add_flag("--json", opt->json, "JSON on stdout");
    auto* record = cmd->add_subcommand("record", "Record a step's result (the JSON another trident command wrote)");
    record->add_option("DIR", opt->dir, "Case folder (created when absent)")->required();
    record->add_option("STEP", opt->step, "One of " + stepList())->required();
    record->add_option("FILE", opt->file,
                       "load_image: `dicom info --json`; plan: the plan file; calibrate_instrument: the instrument "
                       "file; register: `register --json`; verify: `report --json`")
        ->required()
        ->check(CLI::ExistingFile);
    record->add_option("--anatomy", opt->anatomy, "With plan: the anatomy file (nerve canal) the plan was checked against")
        ->check(CLI::ExistingFile);
    record->add_flag("--json", opt->json, "The case status after recording, as JSON");
    auto* reg = cmd->add_subcommand("register", "Register through the site's registration method and record the step");
    reg->add_option("DIR", opt->dir, "Case folder (created when absent)")->required();
    reg->add_option("--image-points", opt->image, "CSV of the fiducials in the image (with --trace: the coarse landmarks)")
        ->check(CLI::ExistingFile);
    reg->add_option("--tracker-points", opt->tracker, "CSV of the fiducials (or landmarks) touched, reference frame")
        ->check(CLI::ExistingFile);
    reg->add_option("--trace", opt->trace, "CSV of points traced on the teeth, reference frame (trace registration)")
        ->check(CLI::ExistingFile);
    reg->add_option("--volume", opt->volume, "With --trace: the CBCT (DICOM folder); default: the case's loaded image")
        ->check(CLI::ExistingDirectory);
    reg->add_option("--site", opt->site, "Site file: its registration methods and limits")->check(CLI::ExistingFile);
    reg->add_option("--method", opt->method, "Registration plugin (one the site offers; default: the site's first)");
    reg->add_flag("--ordered", opt->ordered, "The tracker points are in the image fiducials' order");
    reg->add_option("--target", opt->targets, "Point x,y,z (image mm) where the error is predicted; repeatable");
    reg->add_flag("--json", opt->json, "The case status after recording, as JSON");
    return [opt, record, reg]() -> int {
        auto wf = nav::CaseWorkflow::open(opt->dir);
        if (reg->parsed()) {
            kernel::Session session(opt->site.empty() ? kernel::defaultSite() : kernel::loadSiteConfig(opt->site));
            const auto& roles = session.roles();
            if (opt->image.empty() != opt->tracker.empty()) {
                throw ConfigError(opt->image.empty() ? "--image-points" : "--tracker-points",
                                  "--image-points and --tracker-points go together");
            }
            if (opt->trace.empty() && opt->image.empty()) {
                throw ConfigError("--image-points", "give the fiducials (--image-points and --tracker-points) or a --trace");
            }
            if (opt->trace.empty() && !opt->volume.empty()) throw ConfigError("--volume", "--volume goes with --trace");
            RegistrationInput input;
            input.limits = roles.registrationLimits();
            input.ordered = opt->ordered;
            if (!opt->image.empty()) {
                for (const auto& p : registration::readPointsCsv(opt->image)) input.fixed.push_back({frames::kImage, p});
                for (const auto& p : registration::readPointsCsv(opt->tracker))
                    input.moving.push_back({frames::kReference, p});
            }
            Volume volume;
            if (!opt->trace.empty()) {
                for (const auto& p : registration::readPointsCsv(opt->trace)) input.trace.push_back({frames::kReference, p});
                std::filesystem::path dicom = opt->volume;
                if (dicom.empty()) {
                    if (!wf.done(nav::Step::LOAD_IMAGE) || !wf.result(nav::Step::LOAD_IMAGE).contains("dicom_dir")) {
                        throw ConfigError("--volume", "the case has no loaded image folder to match the trace to: give --volume DICOM_DIR");
                    }
                    dicom = wf.result(nav::Step::LOAD_IMAGE).at("dicom_dir").get<std::string>();
                }
                volume = roles.volumeSource()->load(dicom);
                input.volume = &volume;
            }
            for (std::size_t i = 0; i < opt->targets.size(); ++i) {
                input.targets.push_back(
                    {frames::kImage, registration::parsePoint(opt->targets[i], "--target " + std::to_string(i + 1))});
            }
            const std::string plugin = !opt->method.empty() ? opt->method
                                       : !opt->trace.empty() ? roles.registrationMethodFor("trace", "--trace")
                                                             : roles.defaultRegistrationMethod();
            const auto result = roles.registration(plugin)->registerPoints(input);
            if (!result.accepted) {
                std::cerr << "trident: registration refused (not recorded): " << result.message << "\n";
                return kBadInput;
            }
            const auto j = kernel::registrationJson(result, plugin);
            nav::checkStepResult(nav::Step::REGISTER, j, "registration by " + plugin);
            try {
                wf.complete(nav::Step::REGISTER, j);
            } catch (const nav::WorkflowRefused& e) {
                std::cerr << "trident: " << e.what() << "\n";
                return kBadInput;
            }
            if (!opt->json) {
                std::cout << "recorded register from " << plugin << " (" << result.method << "): RMS "
                          << result.fre_rms_mm << " mm over " << result.points_used << " points\n";
            }
        }
        if (record->parsed()) {
            const auto step = nav::stepFromString(opt->step);
            if (!step) throw ConfigError("STEP", "expected one of " + stepList() + "; got \"" + opt->step + "\"");
            if (*step == nav::Step::NAVIGATE)
                throw ConfigError("STEP", "navigate is recorded by `trident run SITE --headless --case DIR`");
            if (!opt->anatomy.empty() && *step != nav::Step::PLAN)
                throw ConfigError("--anatomy", "only the plan step takes an anatomy file");
            config::Json result = config::readJsonFile(opt->file);
            if (*step == nav::Step::PLAN) {
                config::Json wrapped{{"plan", result}};
                if (!opt->anatomy.empty()) wrapped["anatomy"] = config::readJsonFile(opt->anatomy);
                result = std::move(wrapped);
            }
            nav::checkStepResult(*step, result, opt->file);
            std::vector<nav::Step> invalidated;
            for (nav::Step s : nav::kAllSteps) {
                if (wf.done(s)) invalidated.push_back(s);
            }
            try {
                wf.complete(*step, result);
            } catch (const nav::WorkflowRefused& e) {
                std::cerr << "trident: " << e.what() << "\n";
                return kBadInput;
            }
            std::erase_if(invalidated, [&](nav::Step s) { return wf.done(s); });
            if (!opt->json) {
                std::cout << "recorded " << nav::toString(*step) << " from " << opt->file << "\n";
                for (nav::Step s : invalidated)
                    std::cout << "  " << nav::toString(s) << " is no longer valid (kept as " << nav::toString(s)
                              << ".stale.json): redo it\n";
            }
        }
        const auto j = statusJson(wf);
        if (opt->json) {
            std::cout << j.dump(2) << "\n";
        } else {
            printStatus(j);
        }
        return kOk;
    };
}

}  // namespace trident::cli
