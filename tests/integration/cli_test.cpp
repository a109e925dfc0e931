// The `trident` command: exit codes, plugin listing, the headless shell.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <csignal>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "../unit/test_files.hpp"

#include "cli_run.hpp"
#include "trident/sdk/version.hpp"

namespace {

using trident::test::run;
using trident::test::runStdout;

const std::string kSource = TRIDENT_SOURCE_DIR;
const std::string kFixtures = TRIDENT_FIXTURE_PLUGIN_DIR;

std::string simulatorSite(const trident::test::TempDir& dir, const std::string& tracker) {
    return dir
        .write("site.json", R"({"site": "cli test", "plugins": {"dirs": [")" + kFixtures + R"("]},
          "tracker": )" + tracker + R"(,
          "tools": [")" + kSource + R"(/resources/tools/handpiece_t.json"],
          "logging": {"dir": ")" + (dir.path() / "logs").string() + R"("}})")
        .string();
}

}  // namespace

TEST(Cli, VersionAndUsageExitCodes) {
    const auto v = run("--version");
    EXPECT_EQ(v.code, 0);
    EXPECT_NE(v.out.find("trident " TRIDENT_VERSION_STRING), std::string::npos) << v.out;
    EXPECT_EQ(run("").code, 2);
    EXPECT_EQ(run("--no-such-flag").code, 2);
    EXPECT_EQ(run("run").code, 2);  // SITE is required
    EXPECT_EQ(run("run site.json --duration -1").code, 2);
    EXPECT_EQ(run("plugins --help").code, 0);
    EXPECT_EQ(run("run --help").code, 0);
}

TEST(Cli, PluginsJsonListsEveryBuiltPluginWithItsManifest) {
    const auto r = runStdout("plugins --json");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    // The kinds of the plugins this test knows; any other plugin the build made must declare at least one.
    const std::map<std::string, nlohmann::json> known = {
        {"simulated_tracker", {"tracker", "frame_source"}},
        {"trinocular_nir_tracker", {"tracker"}},
        {"frame_folder", {"frame_source"}},
        {"dicom_cbct_loader", {"volume_source"}},
        {"fiducial_registration", {"registration"}},
        {"implant_planner", {"planner"}},
        {"deviation_report", {"reporter"}}};
    std::set<std::string> built;
    std::stringstream csv(TRIDENT_BUILT_PLUGINS);
    for (std::string name; std::getline(csv, name, ',');) built.insert(name);
    for (const auto& [name, kinds] : known) EXPECT_TRUE(built.count(name)) << name << " is not built";
    std::set<std::string> found;
    for (const auto& p : j.at("plugins")) {
        const std::string name = p.at("name");
        found.insert(name);
        ASSERT_TRUE(built.count(name)) << name << " is not a plugin of this build";
        if (known.count(name)) {
            EXPECT_EQ(p.at("kinds"), known.at(name)) << name;
        }
        EXPECT_FALSE(p.at("kinds").empty()) << name;
        EXPECT_EQ(p.at("abi"), trident::kPluginAbiVersion);
        EXPECT_FALSE(p.at("version").get<std::string>().empty());
        EXPECT_FALSE(p.at("description").get<std::string>().empty());
        EXPECT_EQ(p.at("path"), std::string(TRIDENT_PLUGIN_DIR) + "/" + name + ".so");
    }
    EXPECT_EQ(found, built) << r.out;
    EXPECT_TRUE(j.at("refused").empty()) << r.out;
}

TEST(Cli, PluginsListsRefusedPluginsWithTheirReasons) {
    const auto r = runStdout("plugins --json --plugin-dir " + kFixtures);
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    std::map<std::string, std::string> reasons;
    for (const auto& x : j.at("refused")) reasons[x.at("path")] = x.at("reason");
    EXPECT_EQ(reasons.at(kFixtures + "/not_a_library.so"), "not a shared library (no ELF header)");
    EXPECT_NE(reasons.at(kFixtures + "/wrong_abi.so").find("ABI version"), std::string::npos);
    const auto text = runStdout("plugins --plugin-dir " + kFixtures);
    EXPECT_NE(text.out.find("Refused (5):"), std::string::npos) << text.out;
}

TEST(Cli, RunBadSiteExitsWithTwoAndNamesTheField) {
    trident::test::TempDir dir;
    auto r = run("run " + (dir.path() / "absent.json").string() + " --headless");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("absent.json: file not found"), std::string::npos) << r.out;

    const auto typo = dir.write("typo.json", R"({"site": "x", "trakcer": {}})");
    r = run("run " + typo.string() + " --headless");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("typo.json: /trakcer: unknown key"), std::string::npos) << r.out;

    const auto site = simulatorSite(dir, R"({"plugin": "simulated_tracker", "params": {"rate_hz": "fast", "motions": []}})");
    r = run("run " + site + " --headless --duration 0.5");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("/tracker/params/rate_hz: expected a number"), std::string::npos) << r.out;
}

TEST(Cli, RunHeadlessStreamsToolStatusOnceASecond) {
    trident::test::TempDir dir;
    const auto site = simulatorSite(dir, R"({"plugin": "simulated_tracker", "params": {"rate_hz": 50,
        "motions": [{"tool": "handpiece", "type": "pivot", "pivot": [0, 0, 900]}]}})");
    const auto r = runStdout("run " + site + " --headless --duration 2.5 --json");
    ASSERT_EQ(r.code, 0) << r.out;
    std::vector<nlohmann::json> lines;
    std::istringstream in(r.out);
    for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
    ASSERT_EQ(lines.size(), 2u) << r.out;
    for (const auto& l : lines) {
        ASSERT_EQ(l.at("tools").size(), 1u);
        EXPECT_EQ(l.at("tools")[0].at("name"), "handpiece");
        EXPECT_EQ(l.at("tools")[0].at("status"), "OK");
        EXPECT_GT(l.at("tools")[0].at("rate_hz").get<double>(), 0.0);
        // The pivoting tool's origin stays 144 mm (|tip|) from the pivot.
        const auto p = l.at("tools")[0].at("position_mm");
        const double d = std::hypot(p[0].get<double>(), p[1].get<double>(), p[2].get<double>() - 900.0);
        EXPECT_NEAR(d, std::hypot(25.0, 140.0), 0.5);
    }
    EXPECT_GT(lines.back().at("frames").get<int>(), lines.front().at("frames").get<int>());
    // A session log was written.
    EXPECT_FALSE(std::filesystem::is_empty(dir.path() / "logs"));
}

TEST(Cli, APluginThatFailsIsReportedAndTheShellGoesOn) {
    trident::test::TempDir dir;
    const auto site = simulatorSite(dir, R"({"plugin": "throws_on_configure"})");
    const auto r = run("run " + site + " --headless --duration 1.5");
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_NE(r.out.find("failed while being configured: fixture: the device refuses"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("tracker unavailable"), std::string::npos) << r.out;  // still printing status
    EXPECT_NE(r.out.find("refused plugin"), std::string::npos) << r.out;       // the broken fixtures were named
    EXPECT_NE(r.out.find("session ended"), std::string::npos) << r.out;
}

TEST(Cli, RunStopsCleanlyOnSigterm) {
    trident::test::TempDir dir;
    const auto site = simulatorSite(dir, R"({"plugin": "simulated_tracker", "params": {
        "motions": [{"tool": "handpiece", "type": "static", "position": [0, 0, 900]}]}})");
    const auto out = dir.path() / "out.txt";
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        FILE* f = std::freopen(out.c_str(), "w", stderr);
        (void)f;
        execl(TRIDENT_BIN, TRIDENT_BIN, "run", site.c_str(), "--headless", static_cast<char*>(nullptr));
        _exit(127);
    }
    // Wait until the shell reports that the tracker started, then stop it.
    for (int i = 0; i < 200; ++i) {
        usleep(50000);
        std::ifstream in(out);
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (text.find("started") != std::string::npos) break;
    }
    kill(pid, SIGTERM);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    std::ifstream in(out);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("stopped by signal 15"), std::string::npos) << text;
}
