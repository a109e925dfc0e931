#pragma once
// Per-session logging with spdlog: stderr plus one log file per session.
#include <filesystem>
#include <memory>
#include <string>

namespace spdlog {
class logger;
}

namespace trident::kernel {

// The default log folder: $XDG_STATE_HOME/trident/logs, else ~/.local/state/trident/logs.
std::filesystem::path defaultLogDir();

// Creates the folder and "session-YYYYmmdd-HHMMSS-PID.log" in it, makes the logger the default
// one and returns the file's path. `level` is an spdlog level name.
std::filesystem::path startSessionLog(const std::filesystem::path& dir, const std::string& level,
                                      bool console = true);

// Logging to stderr only (commands that keep no session log).
void startConsoleLog(const std::string& level);

}  // namespace trident::kernel
