#pragma once
// The trident-gui command line: trident-gui SITE.json [--case DIR] [--benchmark] [--screenshot-dir DIR]
#include <filesystem>
#include <optional>
#include <string>

class QApplication;

namespace trident::gui {

struct AppOptions {
    std::filesystem::path site;
    std::filesystem::path case_dir;        // default: <state>/trident/cases/case-YYYYmmdd-HHMMSS
    std::filesystem::path screenshot_dir;  // a PNG of the window after each completed step
    bool benchmark = false;
    double benchmark_s = 10.0;
};

// Parses argv; nullopt with `message` (and `exit_code`: 0 for --help, 2 for bad usage) otherwise.
std::optional<AppOptions> parseArgs(int argc, char** argv, std::string& message, int& exit_code);
std::filesystem::path defaultCaseDir();
// Fusion style with a dark palette (also used by the GUI tests).
void applyTheme(QApplication& app);
// Runs the app (QApplication must not exist yet). Returns the process exit code.
int runApp(int argc, char** argv);

}  // namespace trident::gui
