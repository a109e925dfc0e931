#pragma once
// Tool pose recordings on disk (BRIEF section 4): a folder of text files holding one 4x4 row-major
// tool -> world matrix each (translation in mm), or a CSV file with 16 values a row.
//
// Every error is a trident::ConfigError whose where() names the file and, where it applies, the
// line ("poses.csv:12"), and whose message says what was expected and what was found. A NaN or
// infinite value, a last row other than 0 0 0 1, a rotation block that is not orthonormal
// (max |R^T R - I| above the tolerance) or a reflection (det R < 0) are errors. Rotations are
// kept exactly as read (not re-orthonormalised).
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

namespace trident::instrument_calibration {

struct PoseSample {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // tool -> world, mm
    std::string source;                                      // "dir/0001.txt" or "poses.csv:12"
};

struct PoseReadOptions {
    double max_orthonormality_error = 1e-3;     // max |R^T R - I| entry
    std::vector<std::string> extensions = {".txt"};  // files of a folder that hold poses (case-insensitive)
};

// One text file holding 16 numbers as 4 rows of 4 (blank lines and '#' comments allowed).
PoseSample readPoseTextFile(const std::filesystem::path& path, const PoseReadOptions& options = {});

// Every file of `folder` with one of the extensions, in natural file-name order (digit runs compare
// as numbers, so "pose_2.txt" comes before "pose_10.txt"; equal-width names sort as plain text).
// Other files (README, LICENSE) are ignored; no pose file at all is an error.
std::vector<PoseSample> readPoseFolder(const std::filesystem::path& folder, const PoseReadOptions& options = {});

// 16 comma-separated values a row, row-major. The first non-blank line may be a header (it is
// skipped when any of its fields is not a number); blank lines and '#' comments are skipped.
std::vector<PoseSample> readPoseCsv(const std::filesystem::path& path, const PoseReadOptions& options = {});

// A folder -> readPoseFolder, a ".csv" file -> readPoseCsv, any other file -> readPoseTextFile.
std::vector<PoseSample> readPoses(const std::filesystem::path& path, const PoseReadOptions& options = {});

std::vector<Eigen::Isometry3d> posesOf(const std::vector<PoseSample>& samples);

}  // namespace trident::instrument_calibration
