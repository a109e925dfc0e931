#include "trident/registration/point_io.hpp"

#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <string_view>

#include "trident/config/text_fields.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::registration {
namespace {

using config::parseNumber;
using config::quoted;
using config::splitComma;
using config::trim;

// Three finite numbers, or an error naming `where`.
Eigen::Vector3d point(std::string_view text, const std::string& where) {
    const auto f = splitComma(text);
    if (f.size() != 3) {
        throw ConfigError(where, "expected a point \"x,y,z\" (3 comma-separated numbers, mm), found " +
                                     std::to_string(f.size()) + (f.size() == 1 ? " field" : " fields"));
    }
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) {
        const auto v = parseNumber(f[static_cast<std::size_t>(k)]);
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
        const std::string_view s = config::withoutComment(line);
        if (s.empty()) continue;
        const bool header = first && [&] {
            for (const auto f : splitComma(s)) {
                if (parseNumber(f)) return false;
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
