// trident: the command-line shell and headless harness.
#include <iostream>
#include <map>

#include "commands.hpp"
#include "trident/sdk/errors.hpp"
#include "trident/sdk/version.hpp"

int main(int argc, char** argv) {
    namespace cli = trident::cli;
    CLI::App app{"Trident: trinocular NIR navigation for dental implant surgery", "trident"};
    app.set_version_flag("--version", std::string("trident ") + TRIDENT_VERSION + " (plugin ABI " +
                                          std::to_string(trident::kPluginAbiVersion) + ")");
    app.require_subcommand(1);
    std::map<CLI::App*, cli::Runner> runners;
    auto add = [&](cli::Runner r) { runners[app.get_subcommands({}).back()] = std::move(r); };
    add(cli::addPluginsCommand(app));
    add(cli::addRunCommand(app));
    add(cli::addTrackCommand(app));
    add(cli::addSimulateCommand(app));
    add(cli::addBenchCommand(app));
    add(cli::addCalibrateCommand(app));
    add(cli::addDicomCommand(app));
    add(cli::addRegisterCommand(app));
    add(cli::addPlanCommand(app));
    add(cli::addReportCommand(app));
    add(cli::addReplayCommand(app));
    add(cli::addCaseCommand(app));
    add(cli::addEvaluateCommand(app));
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return cli::kBadInput;
    }
    for (auto* sub : app.get_subcommands()) {
        try {
            return runners.at(sub)();
        } catch (const trident::ConfigError& e) {
            std::cerr << "trident: " << e.what() << "\n";
            return cli::kBadInput;
        } catch (const std::exception& e) {
            std::cerr << "trident: " << e.what() << "\n";
            return cli::kRuntimeFailure;
        }
    }
    return cli::kBadInput;
}
