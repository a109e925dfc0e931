// trident run SITE.json [--headless] [--duration S] [--json]
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "trident/kernel/logging.hpp"
#include "trident/kernel/session.hpp"
#include "trident/kernel/tracking_monitor.hpp"

namespace trident::cli {
namespace {

std::atomic<int> g_signal{0};
extern "C" void onSignal(int sig) { g_signal = sig; }

spdlog::level::level_enum levelOf(kernel::Severity s) {
    switch (s) {
        case kernel::Severity::Info: return spdlog::level::info;
        case kernel::Severity::Warning: return spdlog::level::warn;
        case kernel::Severity::Alarm: return spdlog::level::err;
    }
    return spdlog::level::info;
}

std::string vec3(const Eigen::Vector3d& v) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(2) << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
    return s.str();
}

nlohmann::json statusJson(double t, const kernel::TrackingMonitor& monitor, const std::string& tracker_error) {
    nlohmann::json j{{"t_s", t}, {"frames", monitor.frames()}, {"frame_rate_hz", monitor.frameRateHz()}};
    j["cameras"] = nlohmann::json::object();
    for (const auto& [name, status] : monitor.cameras()) j["cameras"][name] = std::string(toString(status));
    j["tools"] = nlohmann::json::array();
    for (const auto& [name, s] : monitor.tools(SteadyClock::now())) {
        nlohmann::json tj{{"name", name}, {"status", std::string(toString(s.status))}, {"rate_hz", s.usable_rate_hz}};
        if (s.pose) {
            const Eigen::Vector3d p = s.pose->translation();
            tj["position_mm"] = {p.x(), p.y(), p.z()};
        }
        j["tools"].push_back(tj);
    }
    if (!tracker_error.empty()) j["tracker_error"] = tracker_error;
    return j;
}

void printStatus(double t, const kernel::TrackingMonitor& monitor, const std::string& tracker_error) {
    std::ostringstream line;
    line << std::fixed << std::setprecision(1) << "t=" << t << "s  " << monitor.frameRateHz() << " Hz";
    if (!tracker_error.empty()) line << "  tracker unavailable: " << tracker_error;
    if (!monitor.cameras().empty()) {
        line << "  cameras:";
        for (const auto& [name, status] : monitor.cameras()) line << " " << name << "=" << toString(status);
    }
    for (const auto& [name, s] : monitor.tools(SteadyClock::now())) {
        line << "  | " << name << " " << toString(s.status) << " " << std::setprecision(1) << s.usable_rate_hz
             << " Hz";
        if (s.pose) line << " at " << vec3(s.pose->translation()) << " mm";
    }
    std::cout << line.str() << std::endl;
}

}  // namespace

Runner addRunCommand(CLI::App& app) {
    struct Options {
        std::string site;
        bool headless = false;
        double duration = 0.0;
        bool json = false;
    };
    auto opt = std::make_shared<Options>();
    auto* sub = app.add_subcommand("run", "Run the application shell for a site");
    sub->add_option("SITE", opt->site, "Site configuration (JSON)")->required();
    sub->add_flag("--headless", opt->headless, "No GUI: print each tool's status and pose rate once a second");
    sub->add_option("--duration", opt->duration, "Stop after S seconds (default: until SIGINT/SIGTERM)")
        ->check(CLI::PositiveNumber);
    sub->add_flag("--json", opt->json, "Status lines as JSON objects");
    return [opt]() -> int {
        auto site = kernel::loadSiteConfig(opt->site);
        if (!opt->headless) {
            std::cerr << "trident: the clinical GUI is not part of this build; run with --headless\n";
            return kBadInput;
        }
        const auto log_file = kernel::startSessionLog(site.log.dir.value_or(kernel::defaultLogDir()), site.log.level);
        spdlog::info("site '{}' from {}; session log {}", site.name, site.file.string(), log_file.string());

        kernel::Session session(std::move(site));
        session.events().subscribe([](const kernel::Event& e) { spdlog::log(levelOf(e.severity), "{}", e.message); });
        session.announcePlugins();
        kernel::TrackingMonitor monitor(session.events());

        auto opened = session.openTracker();
        int exit_code = opened.tracker ? kOk : (opened.bad_config ? kBadInput : kRuntimeFailure);
        g_signal = 0;
        std::signal(SIGINT, onSignal);
        std::signal(SIGTERM, onSignal);

        const auto t0 = SteadyClock::now();
        auto next_print = t0 + std::chrono::seconds(1);
        auto elapsed = [&] { return std::chrono::duration<double>(SteadyClock::now() - t0).count(); };
        // Every call into the plugin is guarded here, while its library is loaded: an exception
        // object whose type lives in the plugin must not outlive the session.
        auto guarded = [&](const char* what, auto&& call) {
            try {
                call();
                return true;
            } catch (const std::exception& e) {
                opened.error = std::string("tracker ") + what + " failed: " + e.what();
            } catch (...) {
                opened.error = std::string("tracker ") + what + " failed with a non-standard exception";
            }
            session.events().publish(
                {"alarm", session.site().tracker->plugin, kernel::Severity::Alarm, opened.error, now()});
            exit_code = kRuntimeFailure;
            return false;
        };
        if (opened.tracker && guarded("start", [&] { opened.tracker->start(); })) {
            spdlog::info("tracker '{}' started at {:.1f} Hz nominal", session.site().tracker->plugin,
                         opened.tracker->nominalRateHz());
        } else {
            opened.tracker.reset();
        }
        while (g_signal == 0 && (opt->duration <= 0 || elapsed() < opt->duration)) {
            if (opened.tracker) {
                const bool ok = guarded("frame", [&] {
                    if (auto frame = opened.tracker->nextFrame(std::chrono::milliseconds(100))) monitor.observe(*frame);
                });
                if (!ok) {
                    guarded("stop", [&] { opened.tracker->stop(); });
                    opened.tracker.reset();
                }
            } else {
                std::this_thread::sleep_for(std::chrono::milliseconds(50));
            }
            if (SteadyClock::now() >= next_print) {
                next_print += std::chrono::seconds(1);
                if (opt->json) {
                    std::cout << statusJson(elapsed(), monitor, opened.error).dump() << std::endl;
                } else {
                    printStatus(elapsed(), monitor, opened.error);
                }
            }
        }
        if (opened.tracker) guarded("stop", [&] { opened.tracker->stop(); });
        if (g_signal != 0) spdlog::info("stopped by signal {}", g_signal.load());
        spdlog::info("session ended after {:.1f} s, {} frames", elapsed(), monitor.frames());
        std::signal(SIGINT, SIG_DFL);
        std::signal(SIGTERM, SIG_DFL);
        return exit_code;
    };
}

}  // namespace trident::cli
