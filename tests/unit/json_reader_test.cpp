#include <gtest/gtest.h>

#include "config_error.hpp"
#include "test_files.hpp"
#include "trident/config/json_reader.hpp"
#include "trident/config/tool_file.hpp"

using trident::ConfigError;
using namespace trident::config;

namespace {
using trident::test::errorOf;
}  // namespace

TEST(JsonReader, SyntaxErrorNamesFileLineAndColumn) {
    const std::string msg = errorOf([] { parseJson("{\n  \"a\": 1,\n  \"b\": ]\n}", "site.json"); });
    EXPECT_NE(msg.find("site.json:3:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("invalid JSON"), std::string::npos) << msg;
}

TEST(JsonReader, NumberOverflowIsAConfigError) {
    const std::string msg = errorOf([] { parseJson(R"({"a": 1e999})", "cal.json"); });
    EXPECT_NE(msg.find("cal.json: invalid JSON"), std::string::npos) << msg;
}

TEST(JsonReader, MissingFileIsNamed) {
    const std::string msg = errorOf([] { readJsonFile("/nonexistent/trident/site.json"); });
    EXPECT_NE(msg.find("/nonexistent/trident/site.json: file not found"), std::string::npos) << msg;
}

TEST(JsonReader, UnknownKeyNamesPathAndAllowedKeys) {
    const Json j = Json::parse(R"({"tracker": {"plugn": "x"}})");
    const JsonReader root(j, "site.json");
    const std::string msg = errorOf([&] { root.child("tracker").expectObject({"plugin", "params"}); });
    EXPECT_NE(msg.find("site.json: /tracker/plugn: unknown key; expected one of: plugin, params"), std::string::npos)
        << msg;
}

TEST(JsonReader, WrongTypeNamesExpectedAndFound) {
    const Json j = Json::parse(R"({"rate_hz": "fast"})");
    const std::string msg = errorOf([&] { JsonReader(j, "p.json").requiredNumber("rate_hz", 0.1, 1000); });
    EXPECT_NE(msg.find("p.json: /rate_hz: expected a number in [0.1, 1000], got a string (\"fast\")"),
              std::string::npos)
        << msg;
}

TEST(JsonReader, MissingRequiredFieldIsNamed) {
    const Json j = Json::parse(R"({"a": {}})");
    const std::string msg = errorOf([&] { JsonReader(j, "s.json").child("a").requiredString("plugin"); });
    EXPECT_NE(msg.find("s.json: /a/plugin: required field is missing (expected a string)"), std::string::npos) << msg;
}

TEST(JsonReader, BadValueOutOfRange) {
    const Json j = Json::parse(R"({"p": -3})");
    const std::string msg = errorOf([&] { JsonReader(j, "s.json").requiredNumber("p", 0.0, 1.0); });
    EXPECT_NE(msg.find("/p: expected a number in [0, 1], got a number (-3)"), std::string::npos) << msg;
}

TEST(JsonReader, ArrayElementErrorsCarryTheirIndex) {
    const Json j = Json::parse(R"({"markers": [[0,0,0], [1, "x", 2]]})");
    const JsonReader root(j, "tool.json");
    const std::string msg = errorOf([&] {
        for (const auto& m : root.array("markers")) m.asVector3();
    });
    EXPECT_NE(msg.find("tool.json: /markers/1/1: expected a finite number"), std::string::npos) << msg;
}

TEST(ToolFile, ReadsAValidTool) {
    const Json j = Json::parse(
        R"({"name": "t", "markers": [[0,0,0],[50,0,0],[0,40,0]], "tip": [0,0,-100], "axis": [0,0,-2]})");
    const auto tool = readToolDefinition(JsonReader(j, "t.json"));
    EXPECT_EQ(tool.name, "t");
    ASSERT_EQ(tool.markers.size(), 3u);
    ASSERT_TRUE(tool.axis.has_value());
    EXPECT_NEAR(tool.axis->norm(), 1.0, 1e-12);
    EXPECT_NEAR(tool.axis->z(), -1.0, 1e-12);
}

TEST(ToolFile, RefusesTooFewOrCollinearOrCoincidentMarkers) {
    auto read = [](const char* text) { return errorOf([&] { readToolDefinition(JsonReader(Json::parse(text), "t.json")); }); };
    EXPECT_NE(read(R"({"name": "t", "markers": [[0,0,0],[50,0,0]]})").find("at least 3 markers"), std::string::npos);
    EXPECT_NE(read(R"({"name": "t", "markers": [[0,0,0],[50,0,0],[100,0,0]]})").find("collinear"), std::string::npos);
    EXPECT_NE(read(R"({"name": "t", "markers": [[0,0,0],[0.2,0,0],[0,40,0]]})").find("less than 1 mm"),
              std::string::npos);
    EXPECT_NE(read(R"({"name": "t", "markers": [[0,0,0],[50,0,0],[0,40,0]], "axis": [0,0,0]})").find("/axis"),
              std::string::npos);
}

TEST(ToolFile, RoundTripsThroughJson) {
    trident::test::TempDir dir;
    const Json j = Json::parse(R"({"name": "ref", "markers": [[0,0,0],[52,0,0],[0,71,0],[41,58,12]], "tip": [1,2,3]})");
    const auto tool = readToolDefinition(JsonReader(j, "t.json"));
    const auto path = dir.write("ref.json", toJson(tool).dump());
    const auto back = loadToolFile(path);
    EXPECT_EQ(back.name, "ref");
    ASSERT_EQ(back.markers.size(), 4u);
    EXPECT_EQ(back.markers[3], tool.markers[3]);
    ASSERT_TRUE(back.tip);
    EXPECT_EQ(*back.tip, *tool.tip);
}
