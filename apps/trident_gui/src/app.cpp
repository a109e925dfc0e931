#include "app.hpp"

#include <QApplication>
#include <QPalette>
#include <QElapsedTimer>
#include <QEventLoop>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "main_window.hpp"
#include "trident/kernel/logging.hpp"
#include "trident/kernel/site_config.hpp"

namespace trident::gui {

namespace {

const char* kUsage =
    "Usage: trident-gui SITE.json [--case DIR] [--benchmark] [--screenshot-dir DIR]\n"
    "  SITE.json            the site configuration (tracker, tools, plugins)\n"
    "  --case DIR           the case folder (created when absent, reopened otherwise)\n"
    "  --benchmark          QA sites: prepare a phantom case, navigate with the simulator for 10 s and print\n"
    "                       the display frame rate, tracking rates (GUI vs headless) and the latency from\n"
    "                       frame capture to the screen as JSON\n"
    "  --screenshot-dir DIR save a screenshot of the window after each completed step\n";

void pump(double seconds) {
    QElapsedTimer t;
    t.start();
    while (t.elapsed() < static_cast<qint64>(seconds * 1000.0)) QApplication::processEvents(QEventLoop::AllEvents, 5);
}

}  // namespace

void applyTheme(QApplication& app) {
    // A dark theme: the operating room is dimmed, and the views are dark.
    app.setStyle("Fusion");
    QPalette p;
    p.setColor(QPalette::Window, QColor(37, 40, 46));
    p.setColor(QPalette::WindowText, QColor(225, 228, 232));
    p.setColor(QPalette::Base, QColor(25, 27, 31));
    p.setColor(QPalette::AlternateBase, QColor(45, 48, 55));
    p.setColor(QPalette::Text, QColor(225, 228, 232));
    p.setColor(QPalette::Button, QColor(52, 56, 64));
    p.setColor(QPalette::ButtonText, QColor(235, 238, 240));
    p.setColor(QPalette::Highlight, QColor(40, 110, 190));
    p.setColor(QPalette::HighlightedText, Qt::white);
    p.setColor(QPalette::ToolTipBase, QColor(52, 56, 64));
    p.setColor(QPalette::ToolTipText, Qt::white);
    p.setColor(QPalette::Disabled, QPalette::ButtonText, QColor(120, 120, 120));
    p.setColor(QPalette::Disabled, QPalette::Text, QColor(120, 120, 120));
    app.setPalette(p);
    QFont f = app.font();
    f.setPointSize(10);
    app.setFont(f);
}

std::optional<AppOptions> parseArgs(int argc, char** argv, std::string& message, int& exit_code) {
    AppOptions o;
    exit_code = 2;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const auto value = [&](const char* name) -> std::optional<std::string> {
            if (i + 1 >= argc) {
                message = std::string(name) + " needs a value\n" + kUsage;
                return std::nullopt;
            }
            return std::string(argv[++i]);
        };
        if (a == "-h" || a == "--help") {
            message = kUsage;
            exit_code = 0;
            return std::nullopt;
        } else if (a == "--case") {
            auto v = value("--case");
            if (!v) return std::nullopt;
            o.case_dir = *v;
        } else if (a == "--screenshot-dir") {
            auto v = value("--screenshot-dir");
            if (!v) return std::nullopt;
            o.screenshot_dir = *v;
        } else if (a == "--benchmark") {
            o.benchmark = true;
        } else if (a.rfind("-", 0) == 0 && a.size() > 1 && a.rfind("-platform", 0) != 0) {
            message = "unknown option " + a + "\n" + kUsage;
            return std::nullopt;
        } else if (o.site.empty()) {
            o.site = a;
        } else {
            message = "unexpected argument " + a + "\n" + kUsage;
            return std::nullopt;
        }
    }
    if (o.site.empty()) {
        message = std::string("a SITE.json is required\n") + kUsage;
        return std::nullopt;
    }
    if (o.case_dir.empty()) o.case_dir = defaultCaseDir();
    return o;
}

std::filesystem::path defaultCaseDir() {
    std::filesystem::path base;
    if (const char* x = std::getenv("XDG_STATE_HOME"); x && *x) {
        base = x;
    } else if (const char* h = std::getenv("HOME"); h && *h) {
        base = std::filesystem::path(h) / ".local" / "state";
    } else {
        base = std::filesystem::temp_directory_path();
    }
    char stamp[32];
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    localtime_r(&t, &tm);
    std::strftime(stamp, sizeof stamp, "case-%Y%m%d-%H%M%S", &tm);
    return base / "trident" / "cases" / stamp;
}

int runApp(int argc, char** argv) {
    std::string message;
    int code = 0;
    const auto options = parseArgs(argc, argv, message, code);
    if (!options) {
        (code == 0 ? std::cout : std::cerr) << message;
        return code;
    }
    kernel::SiteConfig site;
    try {
        site = kernel::loadSiteConfig(options->site);
    } catch (const std::exception& e) {
        std::cerr << "trident-gui: cannot read the site: " << e.what() << "\n";
        return 2;
    }
    try {
        kernel::startSessionLog(site.log.dir.value_or(kernel::defaultLogDir()), site.log.level, !options->benchmark);
    } catch (const std::exception& e) {
        std::cerr << "trident-gui: no session log: " << e.what() << "\n";
    }
    QApplication app(argc, argv);
    applyTheme(app);
    auto tracking = std::make_unique<TrackingService>(site);
    double headless_hz = 0.0, headless_nominal = 0.0;
    if (options->benchmark) {
        // Headless first, in the same run: the tracking thread alone, no window.
        if (!tracking->start()) {
            std::cerr << "trident-gui: --benchmark: the tracker did not start: " << tracking->lastError() << "\n";
            return 2;
        }
        std::this_thread::sleep_for(std::chrono::duration<double>(options->benchmark_s));
        headless_hz = tracking->processedRateHz();
        headless_nominal = tracking->snapshot().nominal_rate_hz;
        tracking->stop();
    }
    MainWindow window(std::move(tracking), options->case_dir);
    window.setScreenshotDir(options->screenshot_dir);
    window.resize(options->benchmark ? 1280 : 1600, options->benchmark ? 720 : 900);
    window.show();
    if (!options->benchmark) return app.exec();

    std::string error;
    if (!window.qaPrepareNavigation(options->case_dir / "phantom", &error)) {
        std::cerr << "trident-gui: --benchmark needs a QA site (simulator with a remote channel): " << error << "\n";
        return 2;
    }
    window.qa()->wander();
    pump(1.0);
    window.clearLatencySamples();
    const int frames0 = window.displayFrames();
    const auto track0 = window.tracking().snapshot().frames;
    QElapsedTimer t;
    t.start();
    pump(options->benchmark_s);
    const double secs = static_cast<double>(t.elapsed()) / 1000.0;
    const double fps = (window.displayFrames() - frames0) / secs;
    const double gui_hz = static_cast<double>(window.tracking().snapshot().frames - track0) / secs;
    if (!options->screenshot_dir.empty()) window.saveScreenshot(options->screenshot_dir / "benchmark.png");
    // Latency percentiles over the drawn frames.
    const auto stats = [](std::vector<double> v) {
        nlohmann::json j = {{"samples", v.size()}};
        if (v.empty()) return j;
        std::sort(v.begin(), v.end());
        double sum = 0.0;
        for (double x : v) sum += x;
        const auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
        j["mean"] = sum / static_cast<double>(v.size());
        j["p50"] = at(0.5);
        j["p95"] = at(0.95);
        j["max"] = v.back();
        return j;
    };
    double load[3] = {0, 0, 0};
    if (getloadavg(load, 3) < 0) load[0] = load[1] = load[2] = -1;
    nlohmann::json out = {{"duration_s", secs},
                          {"display_fps", fps},
                          {"tracking_rate_hz", gui_hz},
                          {"headless_tracking_rate_hz", headless_hz},
                          {"nominal_rate_hz", headless_nominal},
                          {"tracking_ratio", headless_hz > 0 ? gui_hz / headless_hz : 0.0},
                          {"window", {window.width(), window.height()}},
                          {"surface_triangles", window.view3d()->surfaceTriangles()},
                          {"latency_to_screen_ms", stats(window.screenLatencySamples())},
                          {"latency_to_tracking_ms", stats(window.trackingLatencySamples())},
                          {"load_average", {load[0], load[1], load[2]}},
                          {"display_ok", fps >= 15.0},
                          {"tracking_ok", headless_hz > 0 && gui_hz >= 0.9 * headless_hz}};
    std::cout << out.dump(2) << std::endl;
    return 0;
}

}  // namespace trident::gui
