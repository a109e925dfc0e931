#include "trident/registration/point_io.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <string_view>

#include "trident/sdk/errors.hpp"

namespace trident::registration {
namespace {

std::string_view trim(std::string_view s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
    return s;
}

std::optional<double> number(std::string_view token) {
    token = trim(token);
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    if (token.empty()) return std::nullopt;
    double v = 0.0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
    if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
    return v;
}

std::vector<std::string_view> fields(std::string_view s) {
    std::vector<std::string_view> out;
    std::size_t b = 0;
    for (std::size_t i = 0; i <= s.size(); ++i) {
        if (i == s.size() || s[i] == ',') {
            out.push_back(trim(s.substr(b, i - b)));
            b = i + 1;
        }
    }
    return out;
}

std::string quoted(std::string_view t) {
    return "'" + std::string(t.substr(0, 40)) + (t.size() > 40 ? "...'" : "'");
}

// Three finite numbers, or an error naming `where`.
Eigen::Vector3d point(std::string_view text, const std::string& where) {
    const auto f = fields(text);
    if (f.size() != 3) {
        throw ConfigError(where, "expected a point \"x,y,z\" (3 comma-separated numbers, mm), found " +
                                     std::to_string(f.size()) + (f.size() == 1 ? " field" : " fields"));
    }
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) {
        const auto v = number(f[static_cast<std::size_t>(k)]);
        if (!v) {
            throw ConfigError(where, "expected a number for " + std::string(1, "xyz"[k]) + ", found " +
                                         quoted(f[static_cast<std::size_t>(k)]));
        }
        if (!std::isfinite(*v)) throw ConfigError(where, "NaN or infinite " + std::string(1, "xyz"[k]));
        p(k) = *v;
    }
    return p;
}

}  // namespace

Eigen::Vector3d parsePoint(const std::string& text, const std::string& where) { return point(trim(text), where); }

std::vector<Eigen::Vector3d> readPointsCsv(const std::filesystem::path& file) {
    const std::string name = file.string();
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) throw ConfigError(name, "file not found");
    if (std::filesystem::is_directory(file, ec)) throw ConfigError(name, "is a folder; expected a CSV file of points");
    std::ifstream in(file, std::ios::binary);
    if (!in) throw ConfigError(name, "cannot be read");
    std::vector<Eigen::Vector3d> points;
    std::string line;
    bool first = true;
    for (std::size_t n = 1; std::getline(in, line); ++n) {
        std::string_view s(line);
        if (const auto hash = s.find('#'); hash != std::string_view::npos) s = s.substr(0, hash);
        s = trim(s);
        if (s.empty()) continue;
        const bool header = first && [&] {
            for (const auto f : fields(s)) {
                if (number(f)) return false;
            }
            return true;
        }();
        first = false;
        if (header) continue;
        points.push_back(point(s, name + ":" + std::to_string(n)));
    }
    if (points.empty()) throw ConfigError(name, "holds no points; expected one \"x,y,z\" per line");
    return points;
}

}  // namespace trident::registration
