#pragma once
// The `trident` subcommands. Each registers itself on the app and returns its exit code when run:
// 0 ok, 2 bad usage or bad input, 1 runtime failure.
#include <CLI/CLI.hpp>
#include <functional>

namespace trident::cli {

inline constexpr int kOk = 0;
inline constexpr int kRuntimeFailure = 1;
inline constexpr int kBadInput = 2;

using Runner = std::function<int()>;

Runner addPluginsCommand(CLI::App& app);
Runner addRunCommand(CLI::App& app);
Runner addTrackCommand(CLI::App& app);
Runner addSimulateCommand(CLI::App& app);
Runner addBenchCommand(CLI::App& app);
Runner addCalibrateCommand(CLI::App& app);

}  // namespace trident::cli
