#pragma once
// Validated reading of a plugin's parameters (and of any JSON configuration): every error names the
// file, the JSON path, what was expected and what was found. Unknown keys are errors, never ignored.
//
//   void configure(const trident::PluginConfig& config) override {
//       const trident::PluginParams params(config);
//       params.root().expectObject({"rate_hz", "model"});
//       rate_ = params.root().optionalNumber("rate_hz", 30.0, 1.0, 1000.0);
//       model_ = params.optionalPath("model");  // relative to the site file's folder
//   }
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "trident/sdk/config.hpp"
#include "trident/sdk/errors.hpp"

namespace trident {

using Json = nlohmann::json;

// A view on one JSON node, with the file it came from and its JSON pointer.
class ParamReader {
public:
    ParamReader(const Json& node, std::string source, std::string pointer = "");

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

    ParamReader child(std::string_view key) const;  // required object
    std::optional<ParamReader> optionalChild(std::string_view key) const;
    // Elements of a required (or optional, then possibly empty) array.
    std::vector<ParamReader> array(std::string_view key, bool required = true) const;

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

// Parses JSON text; a syntax error names the source, line and column.
Json parseJson(std::string_view text, const std::string& source);
// Short description of a JSON value's type and content, for messages: `a string ("fast")`.
std::string describeJson(const Json& value);

// A plugin's parameters (PluginConfig::params_json) parsed once, read through root(); errors name the
// site file and the field ("site.json: /tracker/params/rate_hz").
class PluginParams {
public:
    explicit PluginParams(const PluginConfig& config)
        : base_dir_(config.base_dir), json_(parseJson(config.params_json, config.where())),
          root_(json_, config.source, config.pointer) {}
    PluginParams(const PluginParams&) = delete;
    PluginParams& operator=(const PluginParams&) = delete;

    const ParamReader& root() const { return root_; }
    // A path parameter; a relative path is resolved against the site file's folder (PluginConfig::base_dir).
    std::optional<std::filesystem::path> optionalPath(std::string_view key) const {
        const auto text = root_.optionalString(key);
        if (!text) return std::nullopt;
        return resolve(*text);
    }
    std::filesystem::path resolve(const std::filesystem::path& path) const {
        if (path.is_absolute() || base_dir_.empty()) return path;
        return (base_dir_ / path).lexically_normal();
    }

private:
    std::filesystem::path base_dir_;
    Json json_;
    ParamReader root_;
};

// ---- implementation

namespace params_detail {

inline std::string escapePointerToken(std::string_view key) {
    std::string out;
    for (char c : key) {
        if (c == '~') out += "~0";
        else if (c == '/') out += "~1";
        else out += c;
    }
    return out;
}

inline std::string formatNumber(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

inline std::string rangeText(double min, double max) {
    const bool lo = std::isfinite(min), hi = std::isfinite(max);
    if (lo && hi) return "a number in [" + params_detail::formatNumber(min) + ", " + params_detail::formatNumber(max) + "]";
    if (lo) return "a number >= " + params_detail::formatNumber(min);
    if (hi) return "a number <= " + params_detail::formatNumber(max);
    return "a finite number";
}

}  // namespace params_detail

inline Json parseJson(std::string_view text, const std::string& source) {
    try {
        return Json::parse(text.begin(), text.end());
    } catch (const Json::parse_error& e) {
        // Turn the byte offset into a line and column.
        std::size_t line = 1, column = 1;
        const std::size_t end = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
        for (std::size_t i = 0; i < end; ++i) {
            if (text[i] == '\n') {
                ++line;
                column = 1;
            } else {
                ++column;
            }
        }
        std::string what = e.what();
        const auto colon = what.find("parse error");
        if (colon != std::string::npos) what = what.substr(colon);
        throw ConfigError(source + ":" + std::to_string(line) + ":" + std::to_string(column),
                          "invalid JSON (" + what + ")");
    } catch (const Json::exception& e) {  // e.g. a number too large for a double
        std::string what = e.what();
        if (const auto end = what.find("] "); what.rfind("[json.exception", 0) == 0 && end != std::string::npos)
            what = what.substr(end + 2);
        throw ConfigError(source, "invalid JSON (" + what + ")");
    }
}

inline std::string describeJson(const Json& v) {
    std::string dump = v.dump();
    if (dump.size() > 40) dump = dump.substr(0, 37) + "...";
    switch (v.type()) {
        case Json::value_t::null: return "null";
        case Json::value_t::boolean: return "a boolean (" + dump + ")";
        case Json::value_t::string: return "a string (" + dump + ")";
        case Json::value_t::number_integer:
        case Json::value_t::number_unsigned:
        case Json::value_t::number_float: return "a number (" + dump + ")";
        case Json::value_t::array: return "an array of " + std::to_string(v.size());
        case Json::value_t::object: return "an object";
        default: return "a value (" + dump + ")";
    }
}

inline ParamReader::ParamReader(const Json& node, std::string source, std::string pointer)
    : node_(&node), source_(std::move(source)), pointer_(std::move(pointer)) {}

inline std::string ParamReader::where() const { return source_ + ": " + (pointer_.empty() ? "/" : pointer_); }

inline std::string ParamReader::where(std::string_view key) const {
    return source_ + ": " + pointer_ + "/" + params_detail::escapePointerToken(key);
}

inline void ParamReader::fail(std::string_view key, const std::string& message) const {
    throw ConfigError(where(key), message);
}

inline void ParamReader::failHere(const std::string& message) const { throw ConfigError(where(), message); }

inline void ParamReader::expectObject(std::initializer_list<std::string_view> allowed) const {
    expectObject(std::vector<std::string>(allowed.begin(), allowed.end()));
}

inline void ParamReader::expectObject(const std::vector<std::string>& allowed) const {
    if (!node_->is_object()) failHere("expected an object, got " + describeJson(*node_));
    for (const auto& [key, value] : node_->items()) {
        if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
            std::string list;
            for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
            fail(key, "unknown key; expected one of: " + list);
        }
    }
}

inline bool ParamReader::has(std::string_view key) const { return get(key) != nullptr; }

inline const Json* ParamReader::get(std::string_view key) const {
    if (!node_->is_object()) failHere("expected an object, got " + describeJson(*node_));
    auto it = node_->find(std::string(key));
    return it == node_->end() ? nullptr : &*it;
}

inline const Json& ParamReader::require(std::string_view key, const char* expected) const {
    const Json* v = get(key);
    if (!v) fail(key, std::string("required field is missing (expected ") + expected + ")");
    return *v;
}

inline std::string ParamReader::requiredString(std::string_view key) const {
    const Json& v = require(key, "a string");
    if (!v.is_string()) fail(key, "expected a string, got " + describeJson(v));
    if (v.get_ref<const std::string&>().empty()) fail(key, "expected a non-empty string");
    return v.get<std::string>();
}

inline std::optional<std::string> ParamReader::optionalString(std::string_view key) const {
    if (!has(key)) return std::nullopt;
    return requiredString(key);
}

inline bool ParamReader::optionalBool(std::string_view key, bool fallback) const {
    const Json* v = get(key);
    if (!v) return fallback;
    if (!v->is_boolean()) fail(key, "expected true or false, got " + describeJson(*v));
    return v->get<bool>();
}

inline double ParamReader::requiredNumber(std::string_view key, double min, double max) const {
    const std::string expected = params_detail::rangeText(min, max);
    const Json& v = require(key, expected.c_str());
    if (!v.is_number()) fail(key, "expected " + expected + ", got " + describeJson(v));
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < min || d > max) fail(key, "expected " + expected + ", got " + describeJson(v));
    return d;
}

inline double ParamReader::optionalNumber(std::string_view key, double fallback, double min, double max) const {
    return has(key) ? requiredNumber(key, min, max) : fallback;
}

inline std::optional<double> ParamReader::maybeNumber(std::string_view key, double min, double max) const {
    if (!has(key)) return std::nullopt;
    return requiredNumber(key, min, max);
}

inline std::int64_t ParamReader::optionalInteger(std::string_view key, std::int64_t fallback, std::int64_t min,
                                         std::int64_t max) const {
    const Json* v = get(key);
    if (!v) return fallback;
    const std::string expected =
        "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    if (!v->is_number_integer()) fail(key, "expected " + expected + ", got " + describeJson(*v));
    const auto i = v->get<std::int64_t>();
    if (i < min || i > max) fail(key, "expected " + expected + ", got " + describeJson(*v));
    return i;
}

inline std::vector<double> ParamReader::requiredNumbers(std::string_view key, std::size_t count) const {
    const std::string expected = "an array of " + std::to_string(count) + " finite numbers";
    const Json& v = require(key, expected.c_str());
    if (!v.is_array() || v.size() != count) fail(key, "expected " + expected + ", got " + describeJson(v));
    std::vector<double> out;
    out.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
        if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) {
            throw ConfigError(where(key) + "/" + std::to_string(i),
                              "expected a finite number, got " + describeJson(v[i]));
        }
        out.push_back(v[i].get<double>());
    }
    return out;
}

inline Eigen::Vector3d ParamReader::requiredVector3(std::string_view key) const {
    const auto n = requiredNumbers(key, 3);
    return {n[0], n[1], n[2]};
}

inline std::optional<Eigen::Vector3d> ParamReader::optionalVector3(std::string_view key) const {
    if (!has(key)) return std::nullopt;
    return requiredVector3(key);
}

inline ParamReader ParamReader::child(std::string_view key) const {
    const Json& v = require(key, "an object");
    if (!v.is_object()) fail(key, "expected an object, got " + describeJson(v));
    return {v, source_, pointer_ + "/" + params_detail::escapePointerToken(key)};
}

inline std::optional<ParamReader> ParamReader::optionalChild(std::string_view key) const {
    if (!has(key)) return std::nullopt;
    return child(key);
}

inline std::vector<ParamReader> ParamReader::array(std::string_view key, bool required) const {
    const Json* v = get(key);
    if (!v) {
        if (required) fail(key, "required field is missing (expected an array)");
        return {};
    }
    if (!v->is_array()) fail(key, "expected an array, got " + describeJson(*v));
    std::vector<ParamReader> out;
    const std::string base = pointer_ + "/" + params_detail::escapePointerToken(key) + "/";
    for (std::size_t i = 0; i < v->size(); ++i) out.emplace_back((*v)[i], source_, base + std::to_string(i));
    return out;
}

inline std::string ParamReader::asString() const {
    if (!node_->is_string() || node_->get_ref<const std::string&>().empty())
        failHere("expected a non-empty string, got " + describeJson(*node_));
    return node_->get<std::string>();
}

inline Eigen::Vector3d ParamReader::asVector3() const {
    if (!node_->is_array() || node_->size() != 3) failHere("expected [x, y, z], got " + describeJson(*node_));
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
        const Json& e = (*node_)[static_cast<std::size_t>(i)];
        if (!e.is_number() || !std::isfinite(e.get<double>()))
            throw ConfigError(where() + "/" + std::to_string(i), "expected a finite number, got " + describeJson(e));
        out[i] = e.get<double>();
    }
    return out;
}

}  // namespace trident
