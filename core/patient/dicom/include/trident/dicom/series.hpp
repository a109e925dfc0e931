#pragma once
// DICOM CT/CBCT series: scan a folder, group by series, sort slices along the slice normal, check the
// geometry (gantry tilt, uneven spacing, missing slices, mixed orientations, duplicate positions) and
// build a regular LPS volume in Hounsfield units. Slice positions that lie on a regular grid within the
// precision their digits were written with are read as that grid, with the original voxels; a series
// tilted or unevenly spaced beyond it is resampled onto a regular grid (the volume's warnings say so and
// why) or, with resampling disabled, refused with the reason.
#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "trident/sdk/volume.hpp"

namespace trident::dicom {

// One series found in a folder; the geometry is the one loadSeries() gives (after regularisation).
struct SeriesInfo {
    std::string study_uid, series_uid, frame_of_reference_uid, modality, manufacturer, description;
    std::vector<std::filesystem::path> files;  // in slice order
    int slices = 0;                            // 2D images (frames) found
    Eigen::Vector3i dims = Eigen::Vector3i::Zero();
    Eigen::Vector3d spacing = Eigen::Vector3d::Zero(), origin = Eigen::Vector3d::Zero();
    Eigen::Matrix3d direction = Eigen::Matrix3d::Identity();
    double gantry_tilt_deg = 0;                           // from the slice positions (shear of the stack)
    double min_slice_gap_mm = 0, max_slice_gap_mm = 0;    // along the slice normal, duplicates removed
    // The slice positions against the nearest regular grid (mm): the largest departure of a slice along the
    // normal and in plane, and the tolerance the stored precision of ImagePositionPatient /
    // ImageOrientationPatient allows, at most a tenth of the gap / pixel spacing (beyond it the series is
    // uneven / tilted and resampled; docs/dicom.md).
    double grid_departure_normal_mm = 0, grid_departure_in_plane_mm = 0;
    double grid_tolerance_normal_mm = 0, grid_tolerance_in_plane_mm = 0;
    bool resampled = false;
    double hu_min = 0, hu_max = 0;
    std::vector<std::string> warnings;
    std::string refusal;  // empty if the series can be loaded; else why not ("file: reason")
    std::string transfer_syntax;  // of the first file
};

struct SkippedFile {
    std::filesystem::path file;
    std::string reason;
};

struct FolderScan {
    std::vector<SeriesInfo> series;    // largest first
    std::vector<SkippedFile> skipped;  // files that are not DICOM images
};

struct LoadOptions {
    bool allow_resample = true;     // false: refuse tilted / uneven series instead of resampling them
    double slice_spacing_mm = 0.0;  // spacing of a resampled grid along the normal; 0 = median slice gap
    bool read_pixels = true;        // scan only: false skips the HU range (headers only)
};

// `path` is a folder (scanned recursively), a DICOMDIR (its folder is scanned) or a single file.
FolderScan scan(const std::filesystem::path& path, const LoadOptions& options = {});
std::vector<SeriesInfo> scanFolder(const std::filesystem::path& dir);  // headers plus HU range

// Loads one series: series_uid "" = the only or else the largest series. Throws ConfigError naming the
// file (or the folder) on bad input or a refused series.
Volume loadSeries(const std::filesystem::path& dir, const std::string& series_uid = "");
Volume loadSeries(const std::filesystem::path& dir, const std::string& series_uid, const LoadOptions& options);

// {"study_uid", "series_uid", "frame_of_reference_uid", "modality", "manufacturer", "description",
//  "transfer_syntax", "slices", "files": [...], "dims": [3], "spacing_mm": [3], "origin_mm": [3],
//  "direction": [[3],[3],[3]] (rows; columns are the i, j, k axes in LPS), "gantry_tilt_deg",
//  "slice_gap_mm": {"min", "max"}, "regular_grid": {"departure_mm": {"normal", "in_plane"},
//  "tolerance_mm": {"normal", "in_plane"}}, "resampled", "hu_range": [min, max], "warnings": [...],
//  "loadable", "refusal"}
nlohmann::json toJson(const SeriesInfo& info);
// {"series": [...], "skipped": [{"file", "reason"}]}
nlohmann::json toJson(const FolderScan& scan);

}  // namespace trident::dicom
