#include "trident/config/json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace trident::config {
namespace {

std::string escapePointerToken(std::string_view key) {
    std::string out;
    for (char c : key) {
        if (c == '~') out += "~0";
        else if (c == '/') out += "~1";
        else out += c;
    }
    return out;
}

std::string formatNumber(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

std::string rangeText(double min, double max) {
    const bool lo = std::isfinite(min), hi = std::isfinite(max);
    if (lo && hi) return "a number in [" + formatNumber(min) + ", " + formatNumber(max) + "]";
    if (lo) return "a number >= " + formatNumber(min);
    if (hi) return "a number <= " + formatNumber(max);
    return "a finite number";
}

}  // namespace

Json parseJson(std::string_view text, const std::string& source) {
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

Json readJsonFile(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw ConfigError(path.string(), "file not found");
    if (std::filesystem::is_directory(path, ec))
        throw ConfigError(path.string(), "is a folder, expected a JSON file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ConfigError(path.string(), "cannot be read");
    std::ostringstream buffer;
    buffer << in.rdbuf();
    return parseJson(buffer.str(), path.string());
}

std::string describe(const Json& v) {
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

JsonReader::JsonReader(const Json& node, std::string source, std::string pointer)
    : node_(&node), source_(std::move(source)), pointer_(std::move(pointer)) {}

std::string JsonReader::where() const { return source_ + ": " + (pointer_.empty() ? "/" : pointer_); }

std::string JsonReader::where(std::string_view key) const {
    return source_ + ": " + pointer_ + "/" + escapePointerToken(key);
}

void JsonReader::fail(std::string_view key, const std::string& message) const {
    throw ConfigError(where(key), message);
}

void JsonReader::failHere(const std::string& message) const { throw ConfigError(where(), message); }

void JsonReader::expectObject(std::initializer_list<std::string_view> allowed) const {
    expectObject(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void JsonReader::expectObject(const std::vector<std::string>& allowed) const {
    if (!node_->is_object()) failHere("expected an object, got " + describe(*node_));
    for (const auto& [key, value] : node_->items()) {
        if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
            std::string list;
            for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
            fail(key, "unknown key; expected one of: " + list);
        }
    }
}

bool JsonReader::has(std::string_view key) const { return get(key) != nullptr; }

const Json* JsonReader::get(std::string_view key) const {
    if (!node_->is_object()) failHere("expected an object, got " + describe(*node_));
    auto it = node_->find(std::string(key));
    return it == node_->end() ? nullptr : &*it;
}

const Json& JsonReader::require(std::string_view key, const char* expected) const {
    const Json* v = get(key);
    if (!v) fail(key, std::string("required field is missing (expected ") + expected + ")");
    return *v;
}

std::string JsonReader::requiredString(std::string_view key) const {
    const Json& v = require(key, "a string");
    if (!v.is_string()) fail(key, "expected a string, got " + describe(v));
    if (v.get_ref<const std::string&>().empty()) fail(key, "expected a non-empty string");
    return v.get<std::string>();
}

std::optional<std::string> JsonReader::optionalString(std::string_view key) const {
    if (!has(key)) return std::nullopt;
    return requiredString(key);
}

bool JsonReader::optionalBool(std::string_view key, bool fallback) const {
    const Json* v = get(key);
    if (!v) return fallback;
    if (!v->is_boolean()) fail(key, "expected true or false, got " + describe(*v));
    return v->get<bool>();
}

double JsonReader::requiredNumber(std::string_view key, double min, double max) const {
    const std::string expected = rangeText(min, max);
    const Json& v = require(key, expected.c_str());
    if (!v.is_number()) fail(key, "expected " + expected + ", got " + describe(v));
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < min || d > max) fail(key, "expected " + expected + ", got " + describe(v));
    return d;
}

double JsonReader::optionalNumber(std::string_view key, double fallback, double min, double max) const {
    return has(key) ? requiredNumber(key, min, max) : fallback;
}

std::optional<double> JsonReader::maybeNumber(std::string_view key, double min, double max) const {
    if (!has(key)) return std::nullopt;
    return requiredNumber(key, min, max);
}

std::int64_t JsonReader::optionalInteger(std::string_view key, std::int64_t fallback, std::int64_t min,
                                         std::int64_t max) const {
    const Json* v = get(key);
    if (!v) return fallback;
    const std::string expected =
        "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    if (!v->is_number_integer()) fail(key, "expected " + expected + ", got " + describe(*v));
    const auto i = v->get<std::int64_t>();
    if (i < min || i > max) fail(key, "expected " + expected + ", got " + describe(*v));
    return i;
}

std::vector<double> JsonReader::requiredNumbers(std::string_view key, std::size_t count) const {
    const std::string expected = "an array of " + std::to_string(count) + " finite numbers";
    const Json& v = require(key, expected.c_str());
    if (!v.is_array() || v.size() != count) fail(key, "expected " + expected + ", got " + describe(v));
    std::vector<double> out;
    out.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
        if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) {
            throw ConfigError(where(key) + "/" + std::to_string(i),
                              "expected a finite number, got " + describe(v[i]));
        }
        out.push_back(v[i].get<double>());
    }
    return out;
}

Eigen::Vector3d JsonReader::requiredVector3(std::string_view key) const {
    const auto n = requiredNumbers(key, 3);
    return {n[0], n[1], n[2]};
}

std::optional<Eigen::Vector3d> JsonReader::optionalVector3(std::string_view key) const {
    if (!has(key)) return std::nullopt;
    return requiredVector3(key);
}

JsonReader JsonReader::child(std::string_view key) const {
    const Json& v = require(key, "an object");
    if (!v.is_object()) fail(key, "expected an object, got " + describe(v));
    return {v, source_, pointer_ + "/" + escapePointerToken(key)};
}

std::optional<JsonReader> JsonReader::optionalChild(std::string_view key) const {
    if (!has(key)) return std::nullopt;
    return child(key);
}

std::vector<JsonReader> JsonReader::array(std::string_view key, bool required) const {
    const Json* v = get(key);
    if (!v) {
        if (required) fail(key, "required field is missing (expected an array)");
        return {};
    }
    if (!v->is_array()) fail(key, "expected an array, got " + describe(*v));
    std::vector<JsonReader> out;
    const std::string base = pointer_ + "/" + escapePointerToken(key) + "/";
    for (std::size_t i = 0; i < v->size(); ++i) out.emplace_back((*v)[i], source_, base + std::to_string(i));
    return out;
}

std::string JsonReader::asString() const {
    if (!node_->is_string() || node_->get_ref<const std::string&>().empty())
        failHere("expected a non-empty string, got " + describe(*node_));
    return node_->get<std::string>();
}

Eigen::Vector3d JsonReader::asVector3() const {
    if (!node_->is_array() || node_->size() != 3) failHere("expected [x, y, z], got " + describe(*node_));
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
        const Json& e = (*node_)[static_cast<std::size_t>(i)];
        if (!e.is_number() || !std::isfinite(e.get<double>()))
            throw ConfigError(where() + "/" + std::to_string(i), "expected a finite number, got " + describe(e));
        out[i] = e.get<double>();
    }
    return out;
}

}  // namespace trident::config
