// trident plan --plan-in P.json | (--implant ID --entry x,y,z --apex x,y,z --series-uid UID)
//              --volume DICOM_DIR --anatomy A.json [--library F] [--margins M.json] [--site SITE.json]
//              [--out P.json] [--json]
//   The volume is read by the site's volume_source and the plan checked by its planner (default:
//   dicom_cbct_loader, implant_planner); --anatomy and --margins are given to the planner.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "trident/kernel/session.hpp"
#include "trident/planning/plan.hpp"
#include "trident/planning/plan_file.hpp"

namespace trident::cli {
namespace {

Eigen::Vector3d parsePoint(const std::string& text, const std::string& option) {
    std::vector<double> v;
    std::stringstream s(text);
    std::string item;
    while (std::getline(s, item, ',')) {
        std::size_t used = 0;
        double d = 0;
        try {
            d = std::stod(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || item.find_first_not_of(" \t", used) != std::string::npos || !std::isfinite(d)) {
            throw ConfigError(option, "expected x,y,z in mm (three finite numbers), got \"" + text + "\"");
        }
        v.push_back(d);
    }
    if (v.size() != 3) throw ConfigError(option, "expected x,y,z in mm (three finite numbers), got \"" + text + "\"");
    return {v[0], v[1], v[2]};
}

// Where the site's plugins are: the site file, or the bundled plugins with their defaults.
kernel::SiteConfig siteOf(const std::string& file) {
    return file.empty() ? kernel::defaultSite() : kernel::loadSiteConfig(file);
}

std::string severityText(const std::string& s) {
    std::string out = s;
    out.resize(8, ' ');
    return out;
}

}  // namespace

Runner addPlanCommand(CLI::App& app) {
    struct Options {
        std::string plan_in, implant, entry, apex, series_uid, volume, anatomy, library, margins, site, out;
        bool json = false;
    };
    auto opt = std::make_shared<Options>();
    auto* sub = app.add_subcommand("plan", "Implant planning: make or load a plan and run its safety checks");
    auto* plan_in = sub->add_option("--plan-in", opt->plan_in, "Plan file to check again")->check(CLI::ExistingFile);
    auto* implant = sub->add_option("--implant", opt->implant, "Implant id from the library (new plan)");
    auto* entry = sub->add_option("--entry", opt->entry, "Entry (platform centre) x,y,z, image LPS mm (new plan)");
    auto* apex = sub->add_option("--apex", opt->apex,
                                 "Apex direction point x,y,z, image LPS mm; the apex is placed at the catalogue length");
    auto* uid = sub->add_option("--series-uid", opt->series_uid, "Series the new plan is drawn in");
    for (auto* o : {implant, entry, apex, uid}) plan_in->excludes(o);
    sub->add_option("--volume", opt->volume, "DICOM folder of the series (read by the site's volume_source)")
        ->required();
    sub->add_option("--anatomy", opt->anatomy, "Anatomy JSON: nerve canal, teeth, other implants (image frame)")
        ->required();
    sub->add_option("--library", opt->library, "Implant library JSON (default: the bundled implants/library.json)");
    sub->add_option("--margins", opt->margins, "JSON object of safety margins (nerve_mm, tooth_mm, ...)");
    sub->add_option("--site", opt->site, "Site file choosing the volume_source and planner plugins")
        ->check(CLI::ExistingFile);
    sub->add_option("--out", opt->out, "Write the checked plan here");
    sub->add_flag("--json", opt->json, "The checked plan as JSON on stdout");
    return [opt]() -> int {
        namespace pl = planning;
        // Cheap input first, so that bad arguments fail before the volume is read.
        const bool fresh = opt->plan_in.empty();
        if (fresh && (opt->implant.empty() || opt->entry.empty() || opt->apex.empty() || opt->series_uid.empty())) {
            std::cerr << "trident: plan needs --plan-in P.json, or all of --implant, --entry, --apex and --series-uid\n";
            return kBadInput;
        }
        ImplantPlan plan;
        std::optional<pl::ImplantLibraryEntry> entry_implant;
        Eigen::Vector3d entry_mm, apex_mm;
        if (fresh) {
            const auto library =
                pl::loadImplantLibrary(opt->library.empty() ? pl::defaultImplantLibraryPath() : std::filesystem::path(opt->library));
            entry_implant = pl::findImplant(library, opt->implant);
            entry_mm = parsePoint(opt->entry, "--entry");
            apex_mm = parsePoint(opt->apex, "--apex");
        } else {
            plan = pl::loadPlan(opt->plan_in);
        }
        nlohmann::json planner_params{{"anatomy", std::filesystem::absolute(opt->anatomy).string()}};
        if (!opt->margins.empty()) planner_params["margins"] = config::readJsonFile(opt->margins);
        kernel::Session session(siteOf(opt->site));
        const auto planner = session.roles().planner(planner_params.dump());

        const nlohmann::json volume_params{{"series_uid", fresh ? opt->series_uid : plan.series_uid}};
        const Volume volume = session.roles().volumeSource(volume_params.dump())->load(opt->volume);
        if (fresh) {
            ImplantPlan bound;
            bound.series_uid = opt->series_uid;
            pl::requireSameSeries(bound, volume);
            plan = pl::makePlan(volume, *entry_implant, entry_mm, apex_mm);
        }
        plan = planner->check(volume, std::move(plan));
        if (!opt->out.empty()) pl::savePlan(plan, opt->out);

        if (opt->json) {
            std::cout << pl::planToJson(plan).dump(2) << "\n";
            return kOk;
        }
        const auto v = [](const Eigen::Vector3d& x) {
            std::ostringstream s;
            s << std::fixed << std::setprecision(2) << "[" << x.x() << ", " << x.y() << ", " << x.z() << "]";
            return s.str();
        };
        std::cout << "plan " << plan.implant.id << " (" << plan.implant.system << ", " << plan.implant.diameter_mm
                  << " x " << plan.implant.length_mm << " mm) in series " << plan.series_uid << "\n  entry "
                  << v(plan.entry_mm) << " mm, apex " << v(plan.apex_mm) << " mm\n";
        for (const auto& w : volume.warnings) std::cout << "  volume: " << w << "\n";
        for (const auto& f : plan.findings) {
            std::cout << "  " << severityText(f.severity) << " " << std::left << std::setw(17) << f.name << " "
                      << f.message << "\n";
        }
        std::cout << "worst finding: " << pl::worstSeverity(plan) << "\n";
        if (!opt->out.empty()) std::cout << "plan written to " << opt->out << "\n";
        return kOk;
    };
}

}  // namespace trident::cli
