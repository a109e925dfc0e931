// Folder scan, series grouping, volume loading and the JSON form of a series.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <system_error>

#include "internal.hpp"
#include "trident/dicom/series.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::dicom {
namespace {

namespace fs = std::filesystem;
using detail::FileHeader;
using detail::Frame;

std::vector<fs::path> listFiles(const fs::path& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw ConfigError(path.string(), "no such file or folder");
    fs::path root = path;
    if (fs::is_regular_file(path, ec)) {
        if (path.filename() != "DICOMDIR") return {path};
        root = path.parent_path().empty() ? fs::path(".") : path.parent_path();  // its folder holds the files
    }
    std::vector<fs::path> files;
    fs::recursive_directory_iterator it(root, fs::directory_options::skip_permission_denied, ec);
    if (ec) throw ConfigError(root.string(), "cannot list the folder: " + ec.message());
    for (const fs::recursive_directory_iterator end; it != end; it.increment(ec)) {
        if (ec) throw ConfigError(root.string(), "cannot list the folder: " + ec.message());
        if (it->is_regular_file(ec)) files.push_back(it->path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

struct Series {
    std::vector<FileHeader> files;
    std::vector<Frame> frames;
    std::string file_problem;  // "file: reason" of the first file whose pixels cannot be decoded
    fs::path problem_file;
    std::string problem;
};

struct Scanned {
    std::vector<Series> series;  // largest first
    std::vector<SkippedFile> skipped;
};

Scanned scanHeaders(const fs::path& path) {
    Scanned out;
    std::map<std::string, Series> by_uid;
    for (const auto& file : listFiles(path)) {
        FileHeader h;
        std::string reason;
        if (!detail::readHeader(file, h, reason)) {
            out.skipped.push_back({file, reason});
            continue;
        }
        Series& s = by_uid[h.series_uid];
        if (s.file_problem.empty() && !h.pixel_problem.empty()) {
            s.file_problem = file.string() + ": " + h.pixel_problem;
            s.problem_file = file;
            s.problem = h.pixel_problem;
        }
        for (const auto& f : h.images) s.frames.push_back(f);
        s.files.push_back(std::move(h));
    }
    for (auto& [uid, s] : by_uid) out.series.push_back(std::move(s));
    std::stable_sort(out.series.begin(), out.series.end(),
                     [](const Series& a, const Series& b) { return a.frames.size() > b.frames.size(); });
    return out;
}

SeriesInfo describe(const Series& s, const detail::Plan& plan) {
    const FileHeader& h = s.files.front();
    SeriesInfo info;
    info.study_uid = h.study_uid;
    info.series_uid = h.series_uid;
    info.frame_of_reference_uid = h.frame_of_reference_uid;
    info.modality = h.modality;
    info.manufacturer = h.manufacturer;
    info.description = h.description;
    info.transfer_syntax = h.transfer_syntax;
    info.slices = static_cast<int>(s.frames.size());
    info.refusal = !s.file_problem.empty() ? s.file_problem : plan.refusal;
    if (plan.refusal.empty()) {
        for (std::size_t i : plan.order) {
            const auto& f = s.frames[i].file;
            if (info.files.empty() || info.files.back() != f) info.files.push_back(f);
        }
        info.dims = plan.dims;
        info.spacing = plan.spacing;
        info.origin = plan.origin;
        info.direction = plan.direction;
        info.gantry_tilt_deg = plan.tilt_deg;
        info.min_slice_gap_mm = plan.min_gap;
        info.max_slice_gap_mm = plan.max_gap;
        info.grid_departure_normal_mm = plan.departure_normal;
        info.grid_departure_in_plane_mm = plan.departure_in_plane;
        info.grid_tolerance_normal_mm = plan.tolerance_normal;
        info.grid_tolerance_in_plane_mm = plan.tolerance_in_plane;
        info.resampled = plan.resample;
    } else {
        for (const auto& f : s.files) info.files.push_back(f.file);
    }
    info.warnings = plan.warnings;
    if (h.series_uid.empty()) info.warnings.push_back("SeriesInstanceUID missing: files without one are grouped together");
    for (const auto& f : s.files) {
        if (f.frame_of_reference_uid != h.frame_of_reference_uid) {
            info.warnings.push_back("mixed FrameOfReferenceUID in the series (" + f.file.filename().string() + ")");
            break;
        }
    }
    for (const auto& f : s.files) {
        if (f.lossy) {
            info.warnings.push_back("lossy compressed images (LossyImageCompression 01)");
            break;
        }
    }
    if (!h.modality.empty() && h.modality != "CT") {
        info.warnings.push_back("modality " + h.modality + ": values are rescaled pixel values, not Hounsfield units");
    }
    return info;
}

// Decodes every frame of the series; frames[i] of the series is images[i].
std::vector<std::vector<std::int16_t>> decodeSeries(const Series& s, std::size_t& clipped) {
    std::vector<std::vector<std::int16_t>> images;
    images.reserve(s.frames.size());
    for (const auto& h : s.files) {
        auto frames = detail::decodeFrames(h, clipped);
        for (std::size_t k = 0; k < h.images.size(); ++k) images.push_back(std::move(frames[k]));
    }
    return images;
}

std::string clipNote(std::size_t clipped) {
    return std::to_string(clipped) + " value(s) outside the int16 range were clamped";
}

}  // namespace

FolderScan scan(const fs::path& path, const LoadOptions& options) {
    const Scanned scanned = scanHeaders(path);
    FolderScan out;
    out.skipped = scanned.skipped;
    for (const auto& s : scanned.series) {
        const auto plan = detail::planGeometry(s.frames, options, s.files.front().gantry_tilt_tag);
        SeriesInfo info = describe(s, plan);
        if (options.read_pixels && info.refusal.empty()) {
            try {
                std::size_t clipped = 0;
                const auto images = decodeSeries(s, clipped);
                double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
                for (std::size_t i : plan.order) {
                    const auto [a, b] = std::minmax_element(images[i].begin(), images[i].end());
                    lo = std::min(lo, static_cast<double>(*a));
                    hi = std::max(hi, static_cast<double>(*b));
                }
                info.hu_min = lo;
                info.hu_max = hi;
                if (clipped) info.warnings.push_back(clipNote(clipped));
            } catch (const ConfigError& e) {
                info.refusal = e.what();
            }
        }
        out.series.push_back(std::move(info));
    }
    return out;
}

std::vector<SeriesInfo> scanFolder(const fs::path& dir) { return scan(dir).series; }

Volume loadSeries(const fs::path& dir, const std::string& series_uid) { return loadSeries(dir, series_uid, {}); }

Volume loadSeries(const fs::path& dir, const std::string& series_uid, const LoadOptions& options) {
    const Scanned scanned = scanHeaders(dir);
    if (scanned.series.empty()) {
        std::string why = "no DICOM image found";
        if (!scanned.skipped.empty()) {
            why += " (" + std::to_string(scanned.skipped.size()) + " file(s) skipped; " +
                   scanned.skipped.front().file.string() + ": " + scanned.skipped.front().reason + ")";
        }
        throw ConfigError(scanned.skipped.size() == 1 ? scanned.skipped.front().file.string() : dir.string(), why);
    }
    const Series* chosen = nullptr;
    if (series_uid.empty()) {
        chosen = &scanned.series.front();
    } else {
        std::string found;
        for (const auto& s : scanned.series) {
            if (s.files.front().series_uid == series_uid) chosen = &s;
            found += (found.empty() ? "" : ", ") + s.files.front().series_uid;
        }
        if (!chosen) throw ConfigError(dir.string(), "no series with SeriesInstanceUID " + series_uid + "; found: " + found);
    }
    const Series& s = *chosen;
    const FileHeader& h = s.files.front();
    const std::string uid_note = "series " + (h.series_uid.empty() ? std::string("(no SeriesInstanceUID)") : h.series_uid);
    if (!s.file_problem.empty()) throw ConfigError(s.problem_file.string(), s.problem);
    const auto plan = detail::planGeometry(s.frames, options, h.gantry_tilt_tag);
    if (!plan.refusal.empty()) throw ConfigError(s.files.size() == 1 ? h.file.string() : dir.string() + " (" + uid_note + ")", plan.refusal);

    std::size_t clipped = 0;
    auto images = decodeSeries(s, clipped);
    Volume v;
    v.series_uid = h.series_uid;
    v.modality = h.modality;
    v.dims = plan.dims;
    v.spacing = plan.spacing;
    v.origin = plan.origin;
    v.direction = plan.direction;
    v.warnings = describe(s, plan).warnings;
    if (clipped) v.warnings.push_back(clipNote(clipped));
    const Frame& first = s.frames[plan.order.front()];
    const std::size_t per_slice = static_cast<std::size_t>(first.rows) * static_cast<std::size_t>(first.cols);
    if (!plan.resample) {
        v.voxels.resize(per_slice * plan.order.size());
        for (std::size_t k = 0; k < plan.order.size(); ++k) {
            std::copy(images[plan.order[k]].begin(), images[plan.order[k]].end(),
                      v.voxels.begin() + static_cast<std::ptrdiff_t>(k * per_slice));
        }
        return v;
    }
    std::vector<const std::int16_t*> slices;
    std::int16_t lo = std::numeric_limits<std::int16_t>::max();
    for (std::size_t i : plan.order) {
        slices.push_back(images[i].data());
        lo = std::min(lo, *std::min_element(images[i].begin(), images[i].end()));
    }
    // Outside the acquired slices: -1024 HU (air) for CT, else the lowest value.
    const std::int16_t pad = h.modality == "CT" ? std::int16_t{-1024} : lo;
    v.voxels = detail::resample(plan, slices, first.rows, first.cols, first.row_spacing, first.col_spacing, pad);
    return v;
}

namespace {
// DICOM text is often ISO 8859 (SpecificCharacterSet ISO_IR 100 and others), not UTF-8, and dump()
// throws on invalid UTF-8: every string of the JSON gets its invalid bytes replaced by U+FFFD.
void makeUtf8(nlohmann::json& j) {
    if (j.is_string()) {
        j = nlohmann::json::parse(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    } else if (j.is_structured()) {
        for (auto& e : j) makeUtf8(e);
    }
}
}  // namespace

nlohmann::json toJson(const SeriesInfo& s) {
    const auto v3 = [](const auto& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
    nlohmann::json j{{"study_uid", s.study_uid},
                     {"series_uid", s.series_uid},
                     {"frame_of_reference_uid", s.frame_of_reference_uid},
                     {"modality", s.modality},
                     {"manufacturer", s.manufacturer},
                     {"description", s.description},
                     {"transfer_syntax", s.transfer_syntax},
                     {"slices", s.slices}};
    j["files"] = nlohmann::json::array();
    for (const auto& f : s.files) j["files"].push_back(f.string());
    j["dims"] = v3(s.dims);
    j["spacing_mm"] = v3(s.spacing);
    j["origin_mm"] = v3(s.origin);
    j["direction"] = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) j["direction"].push_back({s.direction(r, 0), s.direction(r, 1), s.direction(r, 2)});
    j["gantry_tilt_deg"] = s.gantry_tilt_deg;
    j["slice_gap_mm"] = {{"min", s.min_slice_gap_mm}, {"max", s.max_slice_gap_mm}};
    j["regular_grid"] = {
        {"departure_mm", {{"normal", s.grid_departure_normal_mm}, {"in_plane", s.grid_departure_in_plane_mm}}},
        {"tolerance_mm", {{"normal", s.grid_tolerance_normal_mm}, {"in_plane", s.grid_tolerance_in_plane_mm}}}};
    j["resampled"] = s.resampled;
    j["hu_range"] = {s.hu_min, s.hu_max};
    j["warnings"] = s.warnings;
    j["loadable"] = s.refusal.empty();
    j["refusal"] = s.refusal.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.refusal);
    makeUtf8(j);
    return j;
}

nlohmann::json toJson(const FolderScan& scan) {
    nlohmann::json j{{"series", nlohmann::json::array()}, {"skipped", nlohmann::json::array()}};
    for (const auto& s : scan.series) j["series"].push_back(toJson(s));
    for (const auto& f : scan.skipped) j["skipped"].push_back({{"file", f.file.string()}, {"reason", f.reason}});
    makeUtf8(j["skipped"]);
    return j;
}

}  // namespace trident::dicom
