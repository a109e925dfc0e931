#include "trident/kernel/logging.hpp"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdlib>
#include <ctime>

#include "trident/sdk/errors.hpp"

namespace trident::kernel {
namespace fs = std::filesystem;

fs::path defaultLogDir() {
    if (const char* xdg = std::getenv("XDG_STATE_HOME"); xdg && *xdg) return fs::path(xdg) / "trident" / "logs";
    if (const char* home = std::getenv("HOME"); home && *home)
        return fs::path(home) / ".local" / "state" / "trident" / "logs";
    return fs::temp_directory_path() / "trident-logs";
}

fs::path startSessionLog(const fs::path& dir, const std::string& level, bool console) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw Error(dir.string() + ": cannot create the log folder (" + ec.message() + ")");
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    localtime_r(&t, &tm);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
    const fs::path file = dir / ("session-" + std::string(stamp) + "-" + std::to_string(::getpid()) + ".log");
    std::vector<spdlog::sink_ptr> sinks;
    if (console) sinks.push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
    try {
        sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(file.string(), true));
    } catch (const spdlog::spdlog_ex& e) {
        throw Error(file.string() + ": cannot open the session log (" + e.what() + ")");
    }
    auto logger = std::make_shared<spdlog::logger>("trident", sinks.begin(), sinks.end());
    logger->set_level(spdlog::level::from_str(level));
    logger->flush_on(spdlog::level::info);
    spdlog::set_default_logger(logger);
    return file;
}

void startConsoleLog(const std::string& level) {
    auto logger = spdlog::stderr_color_mt("trident-console");
    logger->set_level(spdlog::level::from_str(level));
    spdlog::set_default_logger(logger);
}

}  // namespace trident::kernel
