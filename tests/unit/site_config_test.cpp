#include <gtest/gtest.h>

#include "test_files.hpp"
#include "trident/kernel/site_config.hpp"

using trident::ConfigError;
using trident::kernel::loadSiteConfig;

namespace {

const char* kTool = R"({"name": "probe", "markers": [[0,0,0],[50,0,0],[0,40,0]], "tip": [0,0,-100]})";

std::string siteError(const std::string& text) {
    trident::test::TempDir dir;
    dir.write("tools/probe.json", kTool);
    const auto site = dir.write("site.json", text);
    try {
        loadSiteConfig(site);
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "<no error>";
}

}  // namespace

TEST(SiteConfig, LoadsAFullSite) {
    trident::test::TempDir dir;
    dir.write("tools/probe.json", kTool);
    const auto file = dir.write("site.json", R"({
      "site": "Lab 2",
      "plugins": {"dirs": ["extra"], "load": ["simulated_tracker"],
                  "pins": {"simulated_tracker": "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef"}},
      "tracker": {"plugin": "simulated_tracker", "params": {"rate_hz": 30}},
      "tools": ["tools/probe.json", {"name": "inline", "markers": [[0,0,0],[10,0,0],[0,10,0]]}],
      "logging": {"dir": "logs", "level": "debug"}
    })");
    const auto site = loadSiteConfig(file);
    EXPECT_EQ(site.name, "Lab 2");
    ASSERT_EQ(site.plugin_dirs.size(), 1u);
    EXPECT_EQ(site.plugin_dirs[0], (dir.path() / "extra").lexically_normal());
    ASSERT_EQ(site.policy.only.size(), 1u);
    EXPECT_EQ(site.policy.pins.at("simulated_tracker").size(), 64u);
    ASSERT_TRUE(site.tracker);
    EXPECT_EQ(site.tracker->plugin, "simulated_tracker");
    EXPECT_EQ(site.tracker->config.params_json, R"({"rate_hz":30})");
    EXPECT_EQ(site.tracker->config.pointer, "/tracker/params");
    EXPECT_EQ(site.tracker->config.source, file.string());
    ASSERT_EQ(site.tools.size(), 2u);
    EXPECT_EQ(site.tools[0].name, "probe");
    EXPECT_EQ(site.tools[1].name, "inline");
    EXPECT_EQ(site.log.level, "debug");
}

TEST(SiteConfig, SafetyStaleLimitIsReadAndRangeChecked) {
    trident::test::TempDir dir;
    const auto with = [&](const std::string& safety) {
        return loadSiteConfig(dir.write("site.json", R"({"site": "x", "safety": )" + safety + "}"));
    };
    EXPECT_DOUBLE_EQ(loadSiteConfig(dir.write("plain.json", R"({"site": "x"})")).safety.stale_after_ms, 100.0);
    EXPECT_DOUBLE_EQ(with(R"({"stale_after_ms": 250})").safety.stale_after_ms, 250.0);
    for (const char* bad : {R"({"stale_after_ms": 5})", R"({"stale_after_ms": 5000})", R"({"stale_after_ms": "x"})"}) {
        const auto msg = siteError(std::string(R"({"site": "x", "safety": )") + bad + "}");
        EXPECT_NE(msg.find("/safety/stale_after_ms"), std::string::npos) << msg;
    }
    const auto msg = siteError(R"({"site": "x", "safety": {"stale_ms": 50}})");
    EXPECT_NE(msg.find("/safety/stale_ms: unknown key"), std::string::npos) << msg;
}

TEST(SiteConfig, UnknownTopLevelKeyIsAnError) {
    const auto msg = siteError(R"({"site": "x", "trackr": {}})");
    EXPECT_NE(msg.find("site.json: /trackr: unknown key"), std::string::npos) << msg;
}

TEST(SiteConfig, UnknownNestedKeyIsAnError) {
    const auto msg = siteError(R"({"site": "x", "logging": {"levl": "info"}})");
    EXPECT_NE(msg.find("/logging/levl: unknown key"), std::string::npos) << msg;
}

TEST(SiteConfig, WrongTypeIsAnError) {
    const auto msg = siteError(R"({"site": "x", "tracker": {"plugin": 7}})");
    EXPECT_NE(msg.find("/tracker/plugin: expected a string, got a number (7)"), std::string::npos) << msg;
}

TEST(SiteConfig, MissingRequiredFieldIsAnError) {
    const auto msg = siteError(R"({"tracker": {"plugin": "a"}})");
    EXPECT_NE(msg.find("site.json: /site: required field is missing"), std::string::npos) << msg;
}

TEST(SiteConfig, BadValuesAreErrors) {
    auto msg = siteError(R"({"site": "x", "logging": {"level": "loud"}})");
    EXPECT_NE(msg.find("/logging/level: expected one of trace"), std::string::npos) << msg;
    msg = siteError(R"({"site": "x", "plugins": {"pins": {"a": "1234"}}})");
    EXPECT_NE(msg.find("/plugins/pins/a: expected a SHA-256 digest"), std::string::npos) << msg;
    msg = siteError(R"({"site": "x", "calibration": "missing.json"})");
    EXPECT_NE(msg.find("/calibration: file not found"), std::string::npos) << msg;
}

TEST(SiteConfig, ToolFileErrorsNameTheToolFile) {
    const auto msg = siteError(R"({"site": "x", "tools": ["tools/absent.json"]})");
    EXPECT_NE(msg.find("absent.json: file not found"), std::string::npos) << msg;
}

TEST(SiteConfig, DuplicateToolNamesAreErrors) {
    const auto msg = siteError(R"({"site": "x", "tools": ["tools/probe.json", "tools/probe.json"]})");
    EXPECT_NE(msg.find("/tools/1: duplicate tool name 'probe'"), std::string::npos) << msg;
}
