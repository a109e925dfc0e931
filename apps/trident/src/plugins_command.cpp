// trident plugins [--json] [--plugin-dir DIR]... [--site SITE.json]
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "trident/kernel/paths.hpp"
#include "trident/kernel/plugin_registry.hpp"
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
    sub->add_option("--site", opt->site, "Apply a site configuration's plugin folders, load list and pins")
        ->check(CLI::ExistingFile);
    return [opt] {
        std::vector<std::filesystem::path> dirs{kernel::bundledPluginDir()};
        kernel::LoadPolicy policy;
        if (!opt->site.empty()) {
            const auto site = kernel::loadSiteConfig(opt->site);
            dirs.insert(dirs.end(), site.plugin_dirs.begin(), site.plugin_dirs.end());
            policy = site.policy;
        }
        for (const auto& d : opt->dirs) dirs.emplace_back(d);
        kernel::PluginRegistry registry;
        registry.scan(dirs, policy);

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
        return kOk;
    };
}

}  // namespace trident::cli
