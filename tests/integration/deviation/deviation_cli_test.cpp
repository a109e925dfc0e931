// trident report (single trial and series) and the deviation_report plugin through the registry.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../../unit/test_files.hpp"
#include "../cli_run.hpp"
#include "trident/kernel/plugin_registry.hpp"

namespace fs = std::filesystem;
using trident::test::run;
using trident::test::runStdout;

namespace {

// This process's folder, removed at exit.
const fs::path& dir() {
    static const trident::test::TempDir d;
    return d.path();
}

std::string write(const std::string& name, const std::string& text) {
    const auto p = dir() / name;
    std::ofstream(p) << text;
    return p.string();
}

using trident::test::readFile;

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::size_t count(const std::string& s, const std::string& part) {
    std::size_t n = 0;
    for (auto p = s.find(part); p != std::string::npos; p = s.find(part, p + 1)) ++n;
    return n;
}

// The page loads nothing: every src= is an inline data: URI, no links, no remote URLs.
void expectSelfContained(const std::string& html) {
    EXPECT_FALSE(contains(html, "http"));
    EXPECT_FALSE(contains(html, "href"));
    EXPECT_FALSE(contains(html, "url("));
    EXPECT_EQ(count(html, "src="), count(html, "src=\"data:image/png;base64,"));
}

// trident with a changed environment (`env_args` for env(1), e.g. "-u DISPLAY PATH=/x"); stdout, and
// stderr unless `stdout_only`.
trident::test::Result runWithEnv(const std::string& env_args, const std::string& args, bool stdout_only = false) {
    const std::string cmd =
        "/usr/bin/env " + env_args + " " + std::string(TRIDENT_BIN) + " " + args + (stdout_only ? "" : " 2>&1");
    trident::test::Result r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    while (std::size_t n = fread(buf, 1, sizeof buf, p)) r.out.append(buf, n);
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

}  // namespace

TEST(ReportCli, Help) {
    const auto r = run("report --help");
    EXPECT_EQ(r.code, 0);
    EXPECT_TRUE(contains(r.out, "--plan")) << r.out;
    EXPECT_TRUE(contains(r.out, "--trials")) << r.out;
}

TEST(ReportCli, SingleTrialFromBoreholePoints) {
    // Planned 10 mm vertical axis; the hole is 0.3 mm off in x, tilted 3 degrees about y and 10.5 mm deep.
    const double th = 3.0 * 3.14159265358979 / 180.0;
    const auto plan = write("plan.json", R"({"series_uid": "1.2.840.1", "implant": {"id": "x"},
        "entry_mm": [10, 20, 30], "apex_mm": [10, 20, 20]})");
    nlohmann::json pts = nlohmann::json::array();
    for (int i = 0; i <= 21; ++i) {
        const double t = 0.5 * i;
        pts.push_back({10.3 - t * std::sin(th), 20.0, 30.0 - t * std::cos(th)});
    }
    const auto actual = write("actual.json", nlohmann::json{{"borehole_points", pts}}.dump());
    const auto out = dir() / "single";
#ifdef TRIDENT_UNDER_SANITIZERS
    // This run renders with VTK through Mesa on Xvfb. Mesa unloads its driver when the X connection
    // closes, so LSan cannot attribute (or suppress) the driver's allocations at exit: leak checking is
    // off for this one process; address and UB checks stay on. The VTK path's leaks are checked in
    // report_render_vtk_test, in process with the driver kept loaded.
    const std::string env = "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1";
#else
    const std::string env;
#endif
    const auto r = runWithEnv(env, "report --plan " + plan + " --actual " + actual + " --out " + out.string() + " --json",
                              true);
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["trials"].size(), 1u);
    const auto& t = j["trials"][0];
    EXPECT_NEAR(t["entry_mm"].get<double>(), 0.3, 1e-6);
    EXPECT_NEAR(t["angle_deg"].get<double>(), 3.0, 1e-6);
    EXPECT_NEAR(t["depth_mm"].get<double>(), 10.5 * std::cos(th) - 10.0, 1e-6);
    const double dx = 0.3 - 10.5 * std::sin(th), dz = 10.0 - 10.5 * std::cos(th);
    EXPECT_NEAR(t["exit_mm"].get<double>(), std::hypot(dx, dz), 1e-6);
    EXPECT_EQ(t["fit"]["points"].get<int>(), 22);
    for (const char* f : {"report.json", "report.csv", "report.html"}) EXPECT_TRUE(fs::exists(out / f)) << f;
    EXPECT_EQ(nlohmann::json::parse(readFile(out / "report.json")), j);
    const auto html = readFile(out / "report.html");
    expectSelfContained(html);
    // Default --plots auto: VTK on a private Xvfb (the tests run without DISPLAY), PNGs embedded.
    EXPECT_EQ(j["plots"]["renderer"], "vtk") << j["plots"].dump();
    EXPECT_EQ(j["plots"]["files"].size(), 3u);
    for (const auto& f : j["plots"]["files"]) EXPECT_TRUE(fs::exists(out / f.get<std::string>())) << f;
    EXPECT_EQ(count(html, "src=\"data:image/png;base64,"), 3u);
    EXPECT_FALSE(contains(html, "<svg"));
    EXPECT_TRUE(contains(html, "renderer &quot;vtk&quot;")) << "the page states the renderer";

    const auto text = runWithEnv(env, "report --plan " + plan + " --actual " + actual + " --out " + out.string() + " --label hole1");
    EXPECT_EQ(text.code, 0) << text.out;
    EXPECT_TRUE(contains(text.out, "hole1")) << text.out;
    EXPECT_TRUE(contains(text.out, "report.html")) << text.out;
}

TEST(ReportCli, SeriesSummary) {
    write("s_plan.json", R"({"entry_mm": [0, 0, 0], "apex_mm": [0, 0, -10]})");
    const auto trials = write("trials.json", R"({"parameters": {"seed": 5, "operator": "sim"}, "trials": [
        {"label": "g1", "plan": "s_plan.json", "actual": {"entry": [0.4, 0, 0], "apex": [0.4, 0, -10]}},
        {"label": "g2", "plan": "s_plan.json", "actual": {"entry": [0, 0.6, 0], "apex": [0, 0.6, -10]}},
        {"label": "g3", "plan": "s_plan.json", "actual": {"entry": [0, 0, 0.8], "apex": [0, 0, -9.2]}}]})");
    const auto out = dir() / "series";
    const auto r = runStdout("report --trials " + trials + " --out " + out.string() + " --plots svg --json");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["summary"]["entry"]["n"].get<int>(), 3);
    EXPECT_NEAR(j["summary"]["entry"]["mean"].get<double>(), 0.6, 1e-12);
    EXPECT_NEAR(j["summary"]["entry"]["std"].get<double>(), 0.2, 1e-12);
    EXPECT_NEAR(j["summary"]["entry"]["max"].get<double>(), 0.8, 1e-12);
    EXPECT_NEAR(j["summary"]["depth"]["max"].get<double>(), -0.8, 1e-12);
    EXPECT_EQ(j["parameters"]["seed"], 5);
    EXPECT_EQ(j["plots"]["renderer"], "svg");
    EXPECT_TRUE(contains(j["plots"]["reason"].get<std::string>(), "requested")) << j["plots"].dump();
    EXPECT_EQ(count(readFile(out / "report.html"), "<svg"), 3u);
    const auto text = run("report --trials " + trials + " --out " + out.string() + " --plots svg");
    EXPECT_EQ(text.code, 0);
    EXPECT_TRUE(contains(text.out, "mean")) << text.out;
    EXPECT_TRUE(contains(text.out, "plots: svg (SVG plots requested")) << text.out;
}

TEST(ReportCli, PlotsFallBackToSvgWithoutDisplayOrXvfb) {
    const auto plan = write("f_plan.json", R"({"entry_mm": [0, 0, 0], "apex_mm": [0, 0, -10]})");
    const auto actual = write("f_actual.json", R"({"entry": [0.5, 0, 0], "apex": [0.5, 0, -10]})");
    const auto empty_path = dir() / "empty_path";
    fs::create_directories(empty_path);
    const std::string env = "-u DISPLAY PATH=" + empty_path.string();
    const auto out = dir() / "fallback";
    auto r = runWithEnv(env, "report --plan " + plan + " --actual " + actual + " --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_TRUE(contains(r.out, "plots: svg (fallback to SVG: VTK rendering unavailable")) << r.out;
    EXPECT_TRUE(contains(r.out, "Xvfb is not found on PATH")) << r.out;
    const auto j = nlohmann::json::parse(readFile(out / "report.json"));
    EXPECT_EQ(j["plots"]["renderer"], "svg");
    EXPECT_TRUE(contains(j["plots"]["reason"].get<std::string>(), "fallback to SVG")) << j["plots"].dump();
    EXPECT_TRUE(j["plots"]["files"].empty());
    const auto html = readFile(out / "report.html");
    EXPECT_EQ(count(html, "<svg"), 3u);
    EXPECT_TRUE(contains(html, "fallback to SVG: VTK rendering unavailable")) << "the page states why";
    expectSelfContained(html);

    // --plots vtk insists: no fallback, exit 1 with the reason.
    r = runWithEnv(env, "report --plan " + plan + " --actual " + actual + " --out " + out.string() + " --plots vtk");
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_TRUE(contains(r.out, "plots = vtk")) << r.out;
    EXPECT_TRUE(contains(r.out, "not found on PATH")) << r.out;
    r = run("report --plan " + plan + " --actual " + actual + " --out " + out.string() + " --plots png");
    EXPECT_EQ(r.code, 2) << r.out;
}

TEST(ReportCli, BadInputExitsTwoNamingTheFileAndField) {
    const auto plan = write("p_ok.json", R"({"entry_mm": [0, 0, 0], "apex_mm": [0, 0, -10]})");
    const auto bad = write("a_bad.json", R"({"entry": [0, 0, 0], "apex": [0, "z", -10]})");
    const auto out = (dir() / "bad").string();
    auto r = run("report --plan " + plan + " --actual " + bad + " --out " + out);
    EXPECT_EQ(r.code, 2);
    EXPECT_TRUE(contains(r.out, "a_bad.json: /apex/1")) << r.out;
    r = run("report --plan " + (dir() / "absent.json").string() + " --actual " + bad + " --out " + out);
    EXPECT_EQ(r.code, 2);
    EXPECT_TRUE(contains(r.out, "absent.json")) << r.out;
    r = run("report --out " + out);
    EXPECT_EQ(r.code, 2);
    r = run("report --plan " + plan + " --out " + out);  // --plan needs --actual
    EXPECT_EQ(r.code, 2);
    r = run("report --trials " + plan + " --plan " + plan + " --actual " + bad + " --out " + out);
    EXPECT_EQ(r.code, 2);
}

TEST(DeviationReportPlugin, ReportsThroughTheRegistry) {
    trident::kernel::PluginRegistry registry;
    ASSERT_TRUE(registry.load(fs::path(TRIDENT_PLUGIN_DIR) / "deviation_report.so"))
        << (registry.refused().empty() ? "" : registry.refused().front().reason);
    const auto* loaded = registry.find("deviation_report");
    ASSERT_NE(loaded, nullptr);
    ASSERT_EQ(loaded->kinds.size(), 1u);
    EXPECT_EQ(loaded->kinds[0], trident::PluginKind::Reporter);
    auto reporter = registry.createReporter("deviation_report");
    trident::PluginConfig cfg;
    cfg.params_json = R"({"parameters": {"from": "plugin"}, "plots": "svg"})";
    cfg.source = "test";
    cfg.pointer = "/reporter/params";
    reporter->configure(cfg);
    trident::Trial t;
    t.label = "p1";
    t.plan.entry_mm = {1, 1, 1};
    t.plan.apex_mm = {1, 1, -9};
    t.actual_entry_mm = {1.5, 1, 1};
    t.actual_apex_mm = {1, 1, -10};
    const auto out = dir() / "plugin";
    const auto devs = reporter->report({t}, out);
    ASSERT_EQ(devs.size(), 1u);
    EXPECT_EQ(devs[0].label, "p1");
    EXPECT_NEAR(devs[0].entry_mm, 0.5, 1e-12);
    EXPECT_NEAR(devs[0].exit_mm, 1.0, 1e-12);
    EXPECT_NEAR(devs[0].depth_mm, 1.0, 1e-12);
    EXPECT_NEAR(devs[0].angle_deg, std::atan2(0.5, 11.0) * 180 / 3.14159265358979, 1e-9);
    const auto j = nlohmann::json::parse(readFile(out / "report.json"));
    EXPECT_EQ(j["parameters"]["from"], "plugin");
    EXPECT_EQ(j["plots"]["renderer"], "svg");

    cfg.params_json = R"({"plots": "png"})";
    try {
        reporter->configure(cfg);
        ADD_FAILURE() << "bad plots accepted";
    } catch (const trident::ConfigError& e) {
        EXPECT_TRUE(contains(e.what(), "test: /reporter/params/plots")) << e.what();
    }

    cfg.params_json = R"({"paramters": {}})";
    try {
        reporter->configure(cfg);
        ADD_FAILURE() << "unknown key accepted";
    } catch (const trident::ConfigError& e) {
        EXPECT_TRUE(contains(e.what(), "test: /reporter/params/paramters")) << e.what();
    }
    trident::Trial degenerate = t;
    degenerate.plan.apex_mm = degenerate.plan.entry_mm;
    EXPECT_THROW(reporter->report({degenerate}, out), trident::ConfigError);
}

// What a caller adds (the experiment): the page title, report.json fields over the reporter's own, and HTML
// sections after the figures; a malformed section names its field.
TEST(DeviationReportPlugin, TakesTheCallersTitleFieldsAndSections) {
    trident::kernel::PluginRegistry registry;
    ASSERT_TRUE(registry.load(fs::path(TRIDENT_PLUGIN_DIR) / "deviation_report.so"));
    auto reporter = registry.createReporter("deviation_report");
    trident::PluginConfig cfg;
    cfg.source = "test";
    cfg.pointer = "/reporter/params";
    cfg.params_json = R"({"plots": "svg", "title": "Bench <run>",
        "json": {"summary": {"source": "caller"}, "budget": [1, 2]},
        "sections": [{"heading": "Budget", "caption": "Lines", "columns": ["a", "b"], "rows": [["x", ""], ["y", "2"]]},
                     {"paragraph": "Run time 1 s."}]})";
    reporter->configure(cfg);
    trident::Trial t;
    t.plan.entry_mm = {0, 0, 0};
    t.plan.apex_mm = {0, 0, -10};
    t.actual_entry_mm = {0.3, 0, 0};
    t.actual_apex_mm = {0.3, 0, -10};
    const auto out = dir() / "plugin-extras";
    const auto devs = reporter->report({t}, out);
    ASSERT_EQ(devs.size(), 1u);
    EXPECT_NEAR(devs[0].entry_mm, 0.3, 1e-12);
    const auto j = nlohmann::json::parse(readFile(out / "report.json"));
    EXPECT_EQ(j["summary"], (nlohmann::json{{"source", "caller"}}));  // the caller's field replaces the reporter's
    EXPECT_EQ(j["budget"], (nlohmann::json{1, 2}));
    EXPECT_EQ(j["trials"].size(), 1u);  // the reporter's own fields stay
    EXPECT_EQ(j["plots"]["renderer"], "svg");
    const auto html = readFile(out / "report.html");
    EXPECT_TRUE(contains(html, "<title>Bench &lt;run&gt;</title>")) << html.substr(0, 400);
    EXPECT_TRUE(contains(html, "Budget"));
    EXPECT_TRUE(contains(html, "<td>y</td>"));
    EXPECT_TRUE(contains(html, "Run time 1 s."));

    cfg.params_json = R"({"sections": [{"columns": ["a", "b"], "rows": [["only one"]]}]})";
    try {
        reporter->configure(cfg);
        ADD_FAILURE() << "a short row accepted";
    } catch (const trident::ConfigError& e) {
        EXPECT_TRUE(contains(e.what(), "test: /reporter/params/sections/0/rows/0")) << e.what();
        EXPECT_TRUE(contains(e.what(), "2 strings")) << e.what();
    }
    cfg.params_json = R"({"json": [1]})";
    EXPECT_THROW(reporter->configure(cfg), trident::ConfigError);
}
