#include "trident/instrument_calibration/pose_io.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <string_view>

#include "trident/config/text_fields.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::instrument_calibration {
namespace {

using config::parseNumber;
using config::quoted;
using config::splitComma;
using config::splitWhitespace;

std::string format(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

std::string readText(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw ConfigError(path.string(), "file not found");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ConfigError(path.string(), "cannot be read");
    std::ostringstream buffer;
    buffer << in.rdbuf();
    return buffer.str();
}

std::vector<std::string_view> lines(const std::string& text) {
    std::vector<std::string_view> out;
    std::string_view all(text);
    std::size_t b = 0;
    for (std::size_t i = 0; i <= all.size(); ++i) {
        if (i == all.size() || all[i] == '\n') {
            if (i < all.size() || i > b) out.push_back(all.substr(b, i - b));
            b = i + 1;
        }
    }
    return out;
}

// Checks a matrix that parsed: finite, last row 0 0 0 1, orthonormal proper rotation.
Eigen::Isometry3d validatedPose(const Eigen::Matrix4d& m, const std::string& where,
                                const std::string& last_row_where, const PoseReadOptions& options) {
    if (!m.allFinite()) {
        throw ConfigError(where, "the pose holds a NaN or infinite value; expected 16 finite numbers");
    }
    const Eigen::RowVector4d last = m.row(3);
    if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6) {
        throw ConfigError(last_row_where, "expected the last row of a rigid 4x4 pose to be 0 0 0 1, found " +
                                              format(last(0)) + " " + format(last(1)) + " " + format(last(2)) +
                                              " " + format(last(3)));
    }
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    const double err = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (!(err <= options.max_orthonormality_error)) {
        throw ConfigError(where, "the rotation is not rigid: max |R^T R - I| = " + format(err) + " (at most " +
                                     format(options.max_orthonormality_error) + " expected)");
    }
    if (r.determinant() < 0.0) {
        throw ConfigError(where, "the rotation is a reflection (det R = " + format(r.determinant()) +
                                     "); expected a proper rotation");
    }
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = r;
    pose.translation() = m.topRightCorner<3, 1>();
    return pose;
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

// Natural order: digit runs compare by value (then by length, for leading zeros), the rest as text.
bool naturalLess(const std::string& a, const std::string& b) {
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        const bool da = std::isdigit(static_cast<unsigned char>(a[i])) != 0;
        const bool db = std::isdigit(static_cast<unsigned char>(b[j])) != 0;
        if (da && db) {
            std::size_t ie = i, je = j;
            while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
            while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
            std::size_t is = i, js = j;  // skip leading zeros for the value comparison
            while (is + 1 < ie && a[is] == '0') ++is;
            while (js + 1 < je && b[js] == '0') ++js;
            const std::size_t la = ie - is, lb = je - js;
            if (la != lb) return la < lb;
            const int c = a.compare(is, la, b, js, lb);
            if (c != 0) return c < 0;
            if (ie - i != je - j) return ie - i < je - j;
            i = ie;
            j = je;
        } else {
            if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
            ++i;
            ++j;
        }
    }
    return a.size() - i < b.size() - j;
}

}  // namespace

PoseSample readPoseTextFile(const std::filesystem::path& path, const PoseReadOptions& options) {
    const std::string file = path.string();
    const std::string text = readText(path);
    const auto all = lines(text);
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    int rows = 0;
    std::size_t first_line = 0, last_line = 0;
    for (std::size_t n = 0; n < all.size(); ++n) {
        const std::string where = file + ":" + std::to_string(n + 1);
        const auto tokens = splitWhitespace(config::withoutComment(all[n]));
        if (tokens.empty()) continue;
        if (rows == 4) {
            throw ConfigError(where, "expected a single 4x4 pose (4 rows of 4 numbers), found a fifth row");
        }
        if (tokens.size() != 4) {
            throw ConfigError(where, "expected 4 numbers in row " + std::to_string(rows + 1) +
                                         " of the 4x4 pose, found " + std::to_string(tokens.size()) + " values");
        }
        for (int c = 0; c < 4; ++c) {
            const auto v = parseNumber(tokens[static_cast<std::size_t>(c)]);
            if (!v) {
                throw ConfigError(where, "expected a number in row " + std::to_string(rows + 1) + ", column " +
                                             std::to_string(c + 1) + ", found " +
                                             quoted(tokens[static_cast<std::size_t>(c)]));
            }
            if (!std::isfinite(*v)) {
                throw ConfigError(where, "NaN or infinite value in row " + std::to_string(rows + 1) + ", column " +
                                             std::to_string(c + 1) + " of the pose; expected a finite number");
            }
            m(rows, c) = *v;
        }
        if (rows == 0) first_line = n + 1;
        last_line = n + 1;
        ++rows;
    }
    if (rows != 4) {
        throw ConfigError(file, "expected a 4x4 pose (4 rows of 4 numbers), found " + std::to_string(rows) +
                                    (rows == 1 ? " row" : " rows"));
    }
    const std::string range = file + ":" + std::to_string(first_line) + "-" + std::to_string(last_line);
    return {validatedPose(m, range, file + ":" + std::to_string(last_line), options), file};
}

std::vector<PoseSample> readPoseFolder(const std::filesystem::path& folder, const PoseReadOptions& options) {
    std::error_code ec;
    if (!std::filesystem::exists(folder, ec)) throw ConfigError(folder.string(), "folder not found");
    if (!std::filesystem::is_directory(folder, ec)) {
        throw ConfigError(folder.string(), "expected a folder of 4x4 pose text files");
    }
    std::vector<std::string> exts;
    for (const auto& e : options.extensions) exts.push_back(lower(e));
    std::vector<std::pair<std::string, std::filesystem::path>> files;
    for (const auto& entry : std::filesystem::directory_iterator(folder)) {
        if (!entry.is_regular_file()) continue;
        const std::string ext = lower(entry.path().extension().string());
        if (std::find(exts.begin(), exts.end(), ext) == exts.end()) continue;
        files.emplace_back(entry.path().filename().string(), entry.path());
    }
    if (files.empty()) {
        std::string list;
        for (const auto& e : options.extensions) list += (list.empty() ? "*" : ", *") + e;
        throw ConfigError(folder.string(), "no pose files (" + list + ") in the folder");
    }
    std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) { return naturalLess(a.first, b.first); });
    std::vector<PoseSample> out;
    out.reserve(files.size());
    for (const auto& [name, path] : files) out.push_back(readPoseTextFile(path, options));
    return out;
}

std::vector<PoseSample> readPoseCsv(const std::filesystem::path& path, const PoseReadOptions& options) {
    const std::string file = path.string();
    const std::string text = readText(path);
    const auto all = lines(text);
    std::vector<PoseSample> out;
    bool first = true;
    for (std::size_t n = 0; n < all.size(); ++n) {
        const std::string where = file + ":" + std::to_string(n + 1);
        const std::string_view line = config::withoutComment(all[n]);
        if (line.empty()) continue;
        const auto fields = splitComma(line);
        std::vector<std::optional<double>> values;
        values.reserve(fields.size());
        bool all_numbers = true;
        for (const auto f : fields) {
            values.push_back(parseNumber(f));
            if (!values.back()) all_numbers = false;
        }
        if (first) {
            first = false;
            if (!all_numbers) continue;  // a header
        }
        if (fields.size() != 16) {
            throw ConfigError(where, "expected 16 comma-separated numbers (a 4x4 row-major pose), found " +
                                         std::to_string(fields.size()) + " values");
        }
        Eigen::Matrix4d m;
        for (std::size_t k = 0; k < 16; ++k) {
            if (!values[k]) {
                throw ConfigError(where, "expected a number in column " + std::to_string(k + 1) + ", found " +
                                             quoted(fields[k]));
            }
            if (!std::isfinite(*values[k])) {
                throw ConfigError(where, "NaN or infinite value in column " + std::to_string(k + 1) +
                                             " of the pose; expected a finite number");
            }
            m(static_cast<Eigen::Index>(k / 4), static_cast<Eigen::Index>(k % 4)) = *values[k];
        }
        out.push_back({validatedPose(m, where, where, options), where});
    }
    if (out.empty()) throw ConfigError(file, "no poses in the file (expected rows of 16 comma-separated numbers)");
    return out;
}

std::vector<PoseSample> readPoses(const std::filesystem::path& path, const PoseReadOptions& options) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) return readPoseFolder(path, options);
    if (!std::filesystem::exists(path, ec)) throw ConfigError(path.string(), "file or folder not found");
    if (lower(path.extension().string()) == ".csv") return readPoseCsv(path, options);
    return {readPoseTextFile(path, options)};
}

std::vector<Eigen::Isometry3d> posesOf(const std::vector<PoseSample>& samples) {
    std::vector<Eigen::Isometry3d> out;
    out.reserve(samples.size());
    for (const auto& s : samples) out.push_back(s.pose);
    return out;
}

}  // namespace trident::instrument_calibration
