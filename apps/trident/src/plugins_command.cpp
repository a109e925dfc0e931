// trident plugins [--json] [--plugin-dir DIR]... [--site SITE.json]
//   With --site: also which plugin serves each role of that site (kernel/roles.hpp).
#include <iomanip>
#include <iostream>
#include <optional>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "trident/kernel/paths.hpp"
#include "trident/kernel/plugin_registry.hpp"
#include "trident/kernel/roles.hpp"
#include "trident/kernel/site_config.hpp"

namespace trident::cli {

Runner addPluginsCommand(CLI::App& app) {
    struct Options {
        bool json = false;
        std::vector<std::string> dirs;
        std::string site;
    };
    auto opt = std::make_shared<Options>();
    auto* sub = app.add_subcommand("plugins", "List the plugins found, with their manifests, and why any was refused");
    sub->add_flag("--json", opt->json, "Machine-readable output on stdout");
    sub->add_option("--plugin-dir", opt->dirs, "Also search this folder (repeatable)");
    sub->add_option("--site", opt->site,
                    "Apply a site configuration's plugin folders, load list and pins, and say which plugin serves "
                    "each of its roles")
        ->check(CLI::ExistingFile);
    return [opt] {
        std::vector<std::filesystem::path> dirs{kernel::bundledPluginDir()};
        std::optional<kernel::SiteConfig> site;
        kernel::LoadPolicy policy;
        if (!opt->site.empty()) {
            site = kernel::loadSiteConfig(opt->site);
            dirs.insert(dirs.end(), site->plugin_dirs.begin(), site->plugin_dirs.end());
            policy = site->policy;
        }
        for (const auto& d : opt->dirs) dirs.emplace_back(d);
        kernel::PluginRegistry registry;
        registry.scan(dirs, policy);
        std::vector<kernel::RoleBinding> roles;
        if (site) roles = kernel::PatientRoles(*site, registry).bindings();
        if (site && site->tracker) roles.insert(roles.begin(), {PluginKind::Tracker, site->tracker->plugin,
                                                                site->file.string() + ": /tracker/plugin", true, true, ""});
        for (auto& b : roles) {
            if (b.role != PluginKind::Tracker) continue;
            const auto* p = registry.find(b.plugin);
            if (!p) b.problem = "not loaded";
        }

        if (opt->json) {
            nlohmann::json out;
            out["plugin_dirs"] = nlohmann::json::array();
            for (const auto& d : dirs) out["plugin_dirs"].push_back(d.string());
            out["plugins"] = nlohmann::json::array();
            for (const auto& p : registry.loaded()) {
                nlohmann::json j{{"name", p.manifest.name},
                                 {"version", p.manifest.version},
                                 {"abi", p.manifest.abi_version},
                                 {"description", p.manifest.description},
                                 {"path", p.file.string()},
                                 {"kinds", nlohmann::json::array()}};
                for (auto k : p.kinds) j["kinds"].push_back(std::string(toString(k)));
                if (!p.sha256.empty()) j["sha256"] = p.sha256;
                out["plugins"].push_back(j);
            }
            out["refused"] = nlohmann::json::array();
            for (const auto& r : registry.refused())
                out["refused"].push_back({{"path", r.file.string()}, {"reason", r.reason}});
            if (site) {
                out["roles"] = nlohmann::json::array();
                for (const auto& b : roles) {
                    out["roles"].push_back({{"role", std::string(toString(b.role))}, {"plugin", b.plugin},
                                            {"field", b.field}, {"from_site", b.from_site}, {"default", b.is_default},
                                            {"ok", b.problem.empty()}, {"problem", b.problem}});
                }
            }
            std::cout << out.dump(2) << "\n";
            return kOk;
        }
        std::cout << "Plugin folders:\n";
        for (const auto& d : dirs) std::cout << "  " << d.string() << "\n";
        std::cout << "Plugins (" << registry.loaded().size() << "):\n";
        for (const auto& p : registry.loaded()) {
            std::string kinds;
            for (auto k : p.kinds) kinds += (kinds.empty() ? "" : ",") + std::string(toString(k));
            std::cout << "  " << p.manifest.name << " " << p.manifest.version << "  [" << kinds << "]  ABI "
                      << p.manifest.abi_version << "\n      " << p.manifest.description << "\n      "
                      << p.file.string() << "\n";
        }
        if (!registry.refused().empty()) {
            std::cout << "Refused (" << registry.refused().size() << "):\n";
            for (const auto& r : registry.refused()) std::cout << "  " << r.file.string() << ": " << r.reason << "\n";
        }
        if (site) {
            std::cout << "Roles of site '" << site->name << "':\n";
            for (const auto& b : roles) {
                std::cout << "  " << std::left << std::setw(18) << toString(b.role) << " " << std::setw(24) << b.plugin
                          << (b.from_site ? b.field : "(default)") << (b.is_default ? "" : "  [offered]")
                          << (b.problem.empty() ? "" : "  PROBLEM: " + b.problem) << "\n";
            }
        }
        return kOk;
    };
}

}  // namespace trident::cli
