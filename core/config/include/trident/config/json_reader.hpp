#pragma once
// Validated reading of JSON configuration: every error names the file, the JSON path,
// what was expected and what was found. Unknown keys are errors, never silently ignored.
#include <Eigen/Core>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trident/sdk/errors.hpp"

namespace trident::config {

using Json = nlohmann::json;

// Parses JSON text; a syntax error names the file, line and column.
Json parseJson(std::string_view text, const std::string& source);
// Reads and parses a file; a missing or unreadable file is a ConfigError naming it.
Json readJsonFile(const std::filesystem::path& path);

// Short description of a JSON value's type and content, for messages: `a string ("fast")`.
std::string describe(const Json& value);

// A view on one JSON node, with the file it came from and its JSON pointer.
class JsonReader {
public:
    JsonReader(const Json& node, std::string source, std::string pointer = "");

    const Json& node() const { return *node_; }
    const std::string& source() const { return source_; }
    const std::string& pointer() const { return pointer_; }
    // "file: /a/b" for this node, or for its child `key`.
    std::string where() const;
    std::string where(std::string_view key) const;

    // Throws unless this node is an object whose keys are all in `allowed`.
    void expectObject(std::initializer_list<std::string_view> allowed) const;
    void expectObject(const std::vector<std::string>& allowed) const;
    bool has(std::string_view key) const;

    [[noreturn]] void fail(std::string_view key, const std::string& message) const;
    [[noreturn]] void failHere(const std::string& message) const;

    std::string requiredString(std::string_view key) const;
    std::optional<std::string> optionalString(std::string_view key) const;
    bool optionalBool(std::string_view key, bool fallback) const;
    // Numbers with an inclusive range; the range is named in the message on failure.
    double requiredNumber(std::string_view key, double min, double max) const;
    double optionalNumber(std::string_view key, double fallback, double min, double max) const;
    std::optional<double> maybeNumber(std::string_view key, double min, double max) const;
    std::int64_t optionalInteger(std::string_view key, std::int64_t fallback, std::int64_t min,
                                 std::int64_t max) const;
    Eigen::Vector3d requiredVector3(std::string_view key) const;
    std::optional<Eigen::Vector3d> optionalVector3(std::string_view key) const;
    // A fixed-length array of finite numbers.
    std::vector<double> requiredNumbers(std::string_view key, std::size_t count) const;

    JsonReader child(std::string_view key) const;  // required object
    std::optional<JsonReader> optionalChild(std::string_view key) const;
    // Elements of a required (or optional, then possibly empty) array.
    std::vector<JsonReader> array(std::string_view key, bool required = true) const;

    // This node read as a value of its own (for array elements).
    std::string asString() const;
    Eigen::Vector3d asVector3() const;

private:
    const Json* get(std::string_view key) const;
    const Json& require(std::string_view key, const char* expected) const;

    const Json* node_;
    std::string source_;
    std::string pointer_;
};

}  // namespace trident::config
