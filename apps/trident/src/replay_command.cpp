// trident replay LOG [--json]: recompute the guidance of a navigation session log and compare.
#include <iostream>

#include "commands.hpp"
#include "trident/navigation/session_log.hpp"

namespace trident::cli {

Runner addReplayCommand(CLI::App& app) {
    struct Options {
        std::string log;
        bool json = false;
    };
    auto opt = std::make_shared<Options>();
    auto* cmd = app.add_subcommand("replay", "Replay a navigation session log and check its guidance values");
    cmd->add_option("LOG", opt->log, "Session log (JSON Lines) written by navigation")->required()->check(CLI::ExistingFile);
    cmd->add_flag("--json", opt->json, "JSON on stdout");
    return [opt]() -> int {
        const auto log = navigation::readSessionLog(opt->log);
        const auto r = navigation::replay(log);
        if (opt->json) {
            std::cout << config::Json{{"frames", r.frames},
                                      {"mismatches", r.mismatches},
                                      {"max_abs_difference", r.max_abs_difference},
                                      {"truncated_lines", log.truncated_lines},
                                      {"differences", r.first_differences}}
                             .dump(2)
                      << "\n";
        } else {
            std::cout << r.frames << " frames replayed, " << r.mismatches << " differ from the log";
            if (log.truncated_lines) std::cout << " (" << log.truncated_lines << " truncated last line skipped)";
            std::cout << "\n";
            for (const auto& d : r.first_differences) std::cout << "  " << d << "\n";
        }
        return r.mismatches == 0 ? kOk : kRuntimeFailure;
    };
}

}  // namespace trident::cli
