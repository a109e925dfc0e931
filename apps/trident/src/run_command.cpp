// trident run SITE.json [--headless] [--duration S] [--json] [--case DIR]
//   the application shell: the site's tracker feeds its sinks and, with --case, the navigator of the case
//   (guidance once a second, every frame in the case's session log, the navigate step recorded at the end).
//   Without --headless it starts the clinical app (trident-gui) beside this binary.
// The per-frame loop is the navigation engine's (core/guidance/navigation_engine); this command is a view of its
// snapshots: a status line once a second, the exit code, the navigate step at the end.
#include <spdlog/spdlog.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <optional>
#include <csignal>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <unistd.h>

#include "commands.hpp"
#include "trident/kernel/logging.hpp"
#include "trident/kernel/roles.hpp"
#include "trident/kernel/session.hpp"
#include "trident/kernel/tracking_monitor.hpp"
#include "trident/navigation/case_setup.hpp"
#include "trident/navigation/session_log.hpp"
#include "trident/navigation_engine/engine.hpp"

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

// The logged frame with its guidance numbers flattened, and left out while the guidance is INVALID.
nlohmann::json guidanceJson(const navigation::NavigationFrame& f) {
    nlohmann::json j = navigation::toJson(f);
    const nlohmann::json g = j["guidance"];
    j.erase("guidance");
    if (!g.is_null() && f.state != navigation::GuidanceState::INVALID) {
        for (const char* k : {"entry_distance_mm", "lateral_mm", "angle_deg", "depth_mm", "depth_to_apex_mm"}) j[k] = g[k];
    }
    return j;
}

// Guidance is shown only while it is VALID or DEGRADED; otherwise the state and why, never old numbers.
std::string guidanceText(const navigation::NavigationFrame& f) {
    std::ostringstream o;
    o << std::fixed << std::setprecision(2) << "guidance " << navigation::toString(f.state);
    if (f.guidance && f.state != navigation::GuidanceState::INVALID) {
        const auto& g = *f.guidance;
        o << " entry " << g.entry_distance_mm << " mm, lateral " << g.lateral_mm << " mm, angle " << g.angle_deg
          << " deg, to apex " << g.depth_to_apex_mm << " mm";
    }
    if (!f.reason.empty()) o << " (" << f.reason << ")";
    for (const auto& a : f.alarms) o << " [" << a.name << "]";
    return o.str();
}

nlohmann::json statusJson(double t, const kernel::TrackingMonitor& monitor, const std::string& tracker_error) {
    const auto now = SteadyClock::now();
    nlohmann::json j{{"t_s", t}, {"frames", monitor.frames()}, {"frame_rate_hz", monitor.frameRateHz(now)}};
    j["cameras"] = nlohmann::json::object();
    for (const auto& [name, status] : monitor.cameras()) j["cameras"][name] = std::string(toString(status));
    j["tools"] = nlohmann::json::array();
    for (const auto& [name, s] : monitor.tools(now)) {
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

// The clinical app beside this binary (bin/trident-gui), or empty when this build has none.
std::filesystem::path guiBinary() {
    std::error_code ec;
    const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) return {};
    const auto gui = self.parent_path() / "trident-gui";
    return std::filesystem::exists(gui, ec) ? gui : std::filesystem::path{};
}

void printStatus(double t, const kernel::TrackingMonitor& monitor, const std::string& tracker_error) {
    const auto now = SteadyClock::now();
    std::ostringstream line;
    line << std::fixed << std::setprecision(1) << "t=" << t << "s  " << monitor.frameRateHz(now) << " Hz";
    if (!tracker_error.empty()) line << "  tracker unavailable: " << tracker_error;
    if (!monitor.cameras().empty()) {
        line << "  cameras:";
        for (const auto& [name, status] : monitor.cameras()) line << " " << name << "=" << toString(status);
    }
    for (const auto& [name, s] : monitor.tools(now)) {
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
        std::string case_dir;
    };
    auto opt = std::make_shared<Options>();
    auto* sub = app.add_subcommand("run", "Run the application shell for a site");
    sub->add_option("SITE", opt->site, "Site configuration (JSON)")->required();
    sub->add_flag("--headless", opt->headless, "No GUI: print each tool's status and pose rate once a second");
    sub->add_option("--duration", opt->duration, "Stop after S seconds (default: until SIGINT/SIGTERM)")
        ->check(CLI::PositiveNumber);
    sub->add_flag("--json", opt->json, "Status lines as JSON objects");
    sub->add_option("--case", opt->case_dir,
                    "Navigate this case (plan, calibrate_instrument and register done; see `trident case`)");
    return [opt]() -> int {
        auto site = kernel::loadSiteConfig(opt->site);
        if (!opt->headless) {
            const auto gui = guiBinary();
            if (gui.empty()) {
                std::cerr << "trident: the clinical app (trident-gui) is not part of this build; run with --headless\n";
                return kBadInput;
            }
            std::vector<std::string> args{gui.string(), opt->site};
            if (!opt->case_dir.empty()) args.insert(args.end(), {"--case", opt->case_dir});
            std::vector<char*> argv;
            for (auto& a : args) argv.push_back(a.data());
            argv.push_back(nullptr);
            ::execv(gui.c_str(), argv.data());
            std::cerr << "trident: could not start " << gui.string() << ": " << std::strerror(errno) << "\n";
            return kRuntimeFailure;
        }
        // The case is read before anything starts: a case that cannot navigate is bad input.
        std::optional<navigation::CaseWorkflow> workflow;
        std::optional<navigation::CaseSetup> setup;
        if (!opt->case_dir.empty()) {
            workflow = navigation::CaseWorkflow::open(opt->case_dir);
            setup = navigation::loadCaseSetup(*workflow);
        }
        const auto log_file = kernel::startSessionLog(site.log.dir.value_or(kernel::defaultLogDir()), site.log.level);
        spdlog::info("site '{}' from {}; session log {}", site.name, site.file.string(), log_file.string());

        kernel::Session session(std::move(site));
        session.events().subscribe([](const kernel::Event& e) { spdlog::log(levelOf(e.severity), "{}", e.message); });
        session.announcePlugins();
        navigation_engine::NavigationEngine engine(session);
        if (workflow) {
            // The instrument through the site's instrument_model plugin (the read above only checked the case).
            setup->instrument = session.roles().instrumentModel()->load(
                workflow->folder() / (std::string(navigation::toString(navigation::Step::CALIBRATE_INSTRUMENT)) + ".json"));
            setup->options.instrument_tool = setup->instrument.tool;
            const auto log_path = navigation_engine::newSessionLogPath(workflow->folder());
            setup->options.stale_after_ms = engine.options().stale_after_ms;
            engine.setNavigation(std::make_unique<navigation::Navigator>(setup->makeNavigator(&session.events())),
                                 log_path);
            spdlog::info("navigating case {} (plan {} at entry {} mm); session log {}", workflow->folder().string(),
                         setup->plan.implant.id, vec3(setup->plan.entry_mm), log_path.string());
        }

        g_signal = 0;
        std::signal(SIGINT, onSignal);
        std::signal(SIGTERM, onSignal);
        const auto started = engine.start();
        int exit_code = kOk;
        if (!started.tracker_started) exit_code = started.bad_config ? kBadInput : kRuntimeFailure;
        if (started.tracker_started) {
            spdlog::info("tracker '{}' started at {:.1f} Hz nominal", session.site().tracker->plugin,
                         engine.snapshot()->nominal_rate_hz);
        }
        for (const auto& r : started.sink_failures) exit_code = r.bad_config ? kBadInput : kRuntimeFailure;

        const auto t0 = SteadyClock::now();
        auto next_print = t0 + std::chrono::seconds(1);
        auto elapsed = [&] { return std::chrono::duration<double>(SteadyClock::now() - t0).count(); };
        while (g_signal == 0 && (opt->duration <= 0 || elapsed() < opt->duration)) {
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
            if (SteadyClock::now() < next_print) continue;
            next_print += std::chrono::seconds(1);
            const auto snap = engine.snapshot();
            const auto& monitor = *snap->monitor;
            const auto shown = SteadyClock::now();
            const auto guidance = snap->guidanceAt(shown);
            const std::string tracker_problem = snap->trackerProblemAt(shown);
            if (opt->json) {
                auto j = statusJson(elapsed(), monitor, tracker_problem);
                if (guidance) j["guidance"] = guidanceJson(*guidance);
                for (const auto& r : snap->sinks) {
                    if (r.running) j["sinks"][r.plugin] = r.status_line;
                }
                if (snap->running) {
                    for (const auto& c : snap->camera_statistics) {
                        j["camera_statistics"].push_back(
                            {{"camera", c.camera}, {"state", c.state}, {"frames_received", c.frames_received},
                             {"frames_delivered", c.frames_delivered}, {"frames_dropped", c.frames_dropped},
                             {"frames_missed", c.frames_missed}, {"reconnects", c.reconnects},
                             {"latency_ms", {{"mean", c.latency_ms_mean}, {"max", c.latency_ms_max}}},
                             {"skew_ms", {{"mean", c.skew_ms_mean}, {"max", c.skew_ms_max}}}});
                    }
                }
                if (const auto& rec = snap->recording) {
                    j["recording"] = {{"delivered", rec->delivered}, {"written", rec->written},
                                      {"dropped", rec->dropped}, {"error", rec->error}};
                }
                std::cout << j.dump() << std::endl;
            } else {
                printStatus(elapsed(), monitor, tracker_problem);
                if (guidance) std::cout << "  " << guidanceText(*guidance) << std::endl;
                for (const auto& r : snap->sinks) {
                    if (r.running && !r.status_line.empty()) std::cout << "  " << r.plugin << ": " << r.status_line << std::endl;
                }
                if (snap->running) {
                    for (const auto& c : snap->camera_statistics) {
                        std::cout << std::fixed << std::setprecision(1) << "  camera " << c.camera << " " << c.state
                                  << ": " << c.frames_delivered << " of " << c.frames_received << " frames delivered, "
                                  << c.frames_dropped << " dropped, " << c.frames_missed << " missed, "
                                  << c.reconnects << " reconnects, latency " << c.latency_ms_mean << "/"
                                  << c.latency_ms_max << " ms, skew " << std::setprecision(2) << c.skew_ms_mean << "/"
                                  << c.skew_ms_max << " ms" << std::endl;
                    }
                }
                if (const auto& rec = snap->recording) {
                    std::cout << "  frame triplets: " << rec->written << " of " << rec->delivered << " written, "
                              << rec->dropped << " dropped" << (rec->error.empty() ? "" : ", stopped: " + rec->error)
                              << std::endl;
                }
            }
        }
        engine.shutdown();  // the tracker, then the sinks
        const auto last = engine.snapshot();
        if (started.tracker_started && last->tracker_failed) exit_code = kRuntimeFailure;  // failed while running
        if (workflow) {
            using navigation::GuidanceState;
            auto nav = engine.clearNavigation();
            const nlohmann::json result{{"session_log", nav.session_log.string()},
                                        {"frames", nav.total()},
                                        {"valid_frames", nav.frames[GuidanceState::VALID]},
                                        {"degraded_frames", nav.frames[GuidanceState::DEGRADED]},
                                        {"invalid_frames", nav.frames[GuidanceState::INVALID]}};
            workflow->complete(navigation::Step::NAVIGATE, result);
            spdlog::info("navigation recorded in case {}: {} frames ({} valid, {} degraded, {} invalid)",
                         workflow->folder().string(), nav.total(), nav.frames[GuidanceState::VALID],
                         nav.frames[GuidanceState::DEGRADED], nav.frames[GuidanceState::INVALID]);
        }
        if (const auto rec = session.recordingStats()) {
            spdlog::info("frame triplets recorded: {} of {} written, {} dropped{}", rec->written, rec->delivered,
                         rec->dropped, rec->error.empty() ? "" : "; recording stopped: " + rec->error);
        }
        if (g_signal != 0) spdlog::info("stopped by signal {}", g_signal.load());
        spdlog::info("session ended after {:.1f} s, {} frames", elapsed(), last->monitor->frames());
        std::signal(SIGINT, SIG_DFL);
        std::signal(SIGTERM, SIG_DFL);
        return exit_code;
    };
}

}  // namespace trident::cli
