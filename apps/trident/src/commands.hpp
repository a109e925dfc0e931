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
Runner addDicomCommand(CLI::App& app);
Runner addRegisterCommand(CLI::App& app);
Runner addPlanCommand(CLI::App& app);
Runner addReportCommand(CLI::App& app);
Runner addReplayCommand(CLI::App& app);
Runner addCaseCommand(CLI::App& app);
Runner addEvaluateCommand(CLI::App& app);

// Subcommands of a parent command: each adds itself under `parent` and returns its runner.
Runner addCalibrateCamerasCommand(CLI::App& parent);  // calibrate cameras
Runner addSimulatePhantomCommand(CLI::App& parent);   // simulate phantom
Runner addSimulateCalibrationCommand(CLI::App& parent);  // simulate calibration (board / wand views)
Runner addSimulateExperimentCommand(CLI::App& parent);   // simulate experiment (the phantom experiment)

}  // namespace trident::cli
