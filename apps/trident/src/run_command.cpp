// trident run SITE.json [--headless] [--duration S] [--json] [--case DIR]
//   the application shell: the site's tracker feeds its sinks and, with --case, the navigator of the case
//   (guidance once a second, every frame in the case's session log, the navigate step recorded at the end).
//   Without --headless it starts the clinical app (trident-gui) beside this binary.
#include <spdlog/spdlog.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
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
#include "trident/kernel/session.hpp"
#include "trident/kernel/tracking_monitor.hpp"
#include "trident/navigation/case_setup.hpp"
#include "trident/navigation/session_log.hpp"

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

// The live navigation of a case: the navigator, its session log and the frame counts per state.
struct CaseNavigation {
    navigation::CaseWorkflow workflow;
    navigation::Navigator navigator;
    navigation::SessionLogWriter log;
    std::optional<navigation::NavigationFrame> last;
    std::map<navigation::GuidanceState, long> frames;
};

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

        const double stale_after_ms = site.safety.stale_after_ms;
        kernel::Session session(std::move(site));
        session.events().subscribe([](const kernel::Event& e) { spdlog::log(levelOf(e.severity), "{}", e.message); });
        session.announcePlugins();
        kernel::TrackingMonitor monitor(session.events(), 1.0, stale_after_ms / 1000.0);
        std::unique_ptr<CaseNavigation> nav;
        if (workflow) {
            char stamp[32];
            const std::time_t wall = std::time(nullptr);
            std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::gmtime(&wall));
            const auto log_path = workflow->folder() / (std::string("navigation-") + stamp + ".jsonl");
            setup->options.stale_after_ms = stale_after_ms;
            auto navigator = setup->makeNavigator(&session.events());
            nav.reset(new CaseNavigation{*workflow, navigator, navigation::SessionLogWriter(log_path, navigator),
                                         std::nullopt, {}});
            spdlog::info("navigating case {} (plan {} at entry {} mm); session log {}", workflow->folder().string(),
                         setup->plan.implant.id, vec3(setup->plan.entry_mm), log_path.string());
        }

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
        auto sinks = session.openSinks();
        for (const auto& r : sinks) {
            if (!r.sink) exit_code = r.bad_config ? kBadInput : kRuntimeFailure;
        }
        std::erase_if(sinks, [](const kernel::SinkOpenResult& r) { return !r.sink; });
        // A sink that throws is dropped with an alarm; tracking and the other sinks go on.
        auto feedSinks = [&](const TrackingFrame& frame) {
            for (auto& r : sinks) {
                try {
                    r.sink->consume(frame);
                    continue;
                } catch (const std::exception& e) {
                    r.error = e.what();
                } catch (...) {
                    r.error = "a non-standard exception";
                }
                session.events().publish({"alarm", r.plugin, kernel::Severity::Alarm,
                                          "sink '" + r.plugin + "' failed and was stopped: " + r.error, now()});
                r.sink.reset();
            }
            std::erase_if(sinks, [](const kernel::SinkOpenResult& r) { return !r.sink; });
        };
        auto onFrame = [&](const TrackingFrame& frame) {
            monitor.observe(frame);
            feedSinks(frame);
            if (nav) {
                const auto shown = SteadyClock::now();
                nav->last = nav->navigator.update(frame, shown);
                nav->log.writeFrame(frame, *nav->last,
                                    std::chrono::duration<double, std::milli>(shown - frame.timestamp.time).count());
                ++nav->frames[nav->last->state];
            }
        };
        // What the status line shows of the guidance: nothing older than the stale limit passes as live.
        auto currentGuidance = [&]() -> std::optional<navigation::NavigationFrame> {
            if (!nav) return std::nullopt;
            if (!nav->last) return navigation::NavigationFrame{{}, navigation::GuidanceState::INVALID, "no frame yet", {}, {}};
            const double age_ms =
                std::chrono::duration<double, std::milli>(SteadyClock::now() - nav->last->timestamp.time).count();
            if (age_ms > nav->navigator.options().stale_after_ms) {
                std::ostringstream why;
                why << "no new frame for " << std::fixed << std::setprecision(0) << age_ms << " ms";
                return navigation::NavigationFrame{nav->last->timestamp, navigation::GuidanceState::INVALID, why.str(), {}, {}};
            }
            return nav->last;
        };
        while (g_signal == 0 && (opt->duration <= 0 || elapsed() < opt->duration)) {
            if (opened.tracker) {
                const bool ok = guarded("frame", [&] {
                    if (auto frame = opened.tracker->nextFrame(std::chrono::milliseconds(100))) onFrame(*frame);
                });
                if (!ok) {
                    guarded("stop", [&] { opened.tracker->stop(); });
                    opened.tracker.reset();
                }
            } else {
                std::this_thread::sleep_for(std::chrono::milliseconds(50));
            }
            monitor.publishStale(SteadyClock::now());
            if (SteadyClock::now() >= next_print) {
                next_print += std::chrono::seconds(1);
                const auto guidance = currentGuidance();
                if (opt->json) {
                    auto j = statusJson(elapsed(), monitor, opened.error);
                    if (guidance) j["guidance"] = guidanceJson(*guidance);
                    for (const auto& r : sinks) j["sinks"][r.plugin] = r.sink->statusLine();
                    if (opened.tracker) {
                        for (const auto& c : opened.tracker->cameraStatistics()) {
                            j["camera_statistics"].push_back(
                                {{"camera", c.camera}, {"state", c.state}, {"frames_received", c.frames_received},
                                 {"frames_delivered", c.frames_delivered}, {"frames_dropped", c.frames_dropped},
                                 {"frames_missed", c.frames_missed}, {"reconnects", c.reconnects},
                                 {"latency_ms", {{"mean", c.latency_ms_mean}, {"max", c.latency_ms_max}}},
                                 {"skew_ms", {{"mean", c.skew_ms_mean}, {"max", c.skew_ms_max}}}});
                        }
                    }
                    if (const auto rec = session.recordingStats()) {
                        j["recording"] = {{"delivered", rec->delivered}, {"written", rec->written},
                                          {"dropped", rec->dropped}, {"error", rec->error}};
                    }
                    std::cout << j.dump() << std::endl;
                } else {
                    printStatus(elapsed(), monitor, opened.error);
                    if (guidance) std::cout << "  " << guidanceText(*guidance) << std::endl;
                    for (const auto& r : sinks) {
                        const auto line = r.sink->statusLine();
                        if (!line.empty()) std::cout << "  " << r.plugin << ": " << line << std::endl;
                    }
                    if (opened.tracker) {
                        for (const auto& c : opened.tracker->cameraStatistics()) {
                            std::cout << std::fixed << std::setprecision(1) << "  camera " << c.camera << " " << c.state
                                      << ": " << c.frames_delivered << " of " << c.frames_received << " frames delivered, "
                                      << c.frames_dropped << " dropped, " << c.frames_missed << " missed, "
                                      << c.reconnects << " reconnects, latency " << c.latency_ms_mean << "/"
                                      << c.latency_ms_max << " ms, skew " << std::setprecision(2) << c.skew_ms_mean << "/"
                                      << c.skew_ms_max << " ms" << std::endl;
                        }
                    }
                    if (const auto rec = session.recordingStats()) {
                        std::cout << "  frame triplets: " << rec->written << " of " << rec->delivered << " written, "
                                  << rec->dropped << " dropped" << (rec->error.empty() ? "" : ", stopped: " + rec->error)
                                  << std::endl;
                    }
                }
            }
        }
        if (opened.tracker) guarded("stop", [&] { opened.tracker->stop(); });
        for (auto& r : sinks) {
            try {
                r.sink->stop();
            } catch (const std::exception& e) {
                spdlog::error("sink '{}' failed to stop: {}", r.plugin, e.what());
            }
        }
        sinks.clear();
        if (nav) {
            using navigation::GuidanceState;
            long total = 0;
            for (const auto& [state, n] : nav->frames) total += n;
            const nlohmann::json result{{"session_log", nav->log.path().string()},
                                        {"frames", total},
                                        {"valid_frames", nav->frames[GuidanceState::VALID]},
                                        {"degraded_frames", nav->frames[GuidanceState::DEGRADED]},
                                        {"invalid_frames", nav->frames[GuidanceState::INVALID]}};
            nav->workflow.complete(navigation::Step::NAVIGATE, result);
            spdlog::info("navigation recorded in case {}: {} frames ({} valid, {} degraded, {} invalid)",
                         nav->workflow.folder().string(), total, nav->frames[GuidanceState::VALID],
                         nav->frames[GuidanceState::DEGRADED], nav->frames[GuidanceState::INVALID]);
        }
        if (const auto rec = session.recordingStats()) {
            spdlog::info("frame triplets recorded: {} of {} written, {} dropped{}", rec->written, rec->delivered,
                         rec->dropped, rec->error.empty() ? "" : "; recording stopped: " + rec->error);
        }
        if (g_signal != 0) spdlog::info("stopped by signal {}", g_signal.load());
        spdlog::info("session ended after {:.1f} s, {} frames", elapsed(), monitor.frames());
        std::signal(SIGINT, SIG_DFL);
        std::signal(SIGTERM, SIG_DFL);
        return exit_code;
    };
}

}  // namespace trident::cli
