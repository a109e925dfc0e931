#pragma once
// Internals of trident_dicom: file headers (DCMTK), slice geometry and resampling (Eigen only).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "trident/dicom/series.hpp"

namespace trident::dicom::detail {

// One decimal string (DS) value as written in the file: the number, and what its digits say about how
// precisely it was written. `quantum` is one unit in the last written digit (10^(exponent - decimals));
// 0 for a value written without a decimal point ("-40", "0", "1e-3"), whose precision is its writer's (see
// uncertainty() in geometry.cpp). `significant` counts the
// digits from the first non-zero one to the last written one (trailing zeros included; 0 for zero) and
// `exponent` is the power of ten of the first non-zero digit.
struct Written {
    double value = 0, quantum = 0;
    int significant = 0, exponent = 0;
};

// Parses one DS value ([+-]digits[.digits][(e|E)[+-]digits], blanks around it); false if it is not one.
bool parseDecimal(const std::string& text, Written& out);

// One 2D image: a single-frame file or one frame of a multi-frame file.
struct Frame {
    std::filesystem::path file;
    int frame = 0;     // index inside its file
    std::int64_t instance = 0;  // InstanceNumber (ties in sorting); x 100000 + frame for a multi-frame file
    bool has_geometry = false;
    std::string geometry_problem;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();                       // ImagePositionPatient
    Eigen::Vector3d row_dir = Eigen::Vector3d::UnitX(), col_dir = Eigen::Vector3d::UnitY();  // IOP
    // The values as written: IPP x, y, z; IOP row x, y, z, col x, y, z; and, for a classic multi-frame
    // image, the frame's GridFrameOffsetVector entry (position = IPP + offset * normal).
    std::array<Written, 3> ipp{};
    std::array<Written, 6> iop{};
    Written grid_offset{};
    double row_spacing = 0, col_spacing = 0;  // PixelSpacing: between rows (along col_dir), between columns
    double thickness = 0;
    int rows = 0, cols = 0;
    double slope = 1, intercept = 0;
};

struct FileHeader {
    std::filesystem::path file;
    std::string study_uid, series_uid, frame_of_reference_uid, modality, manufacturer, description;
    std::string transfer_syntax;  // "name (uid)"
    double gantry_tilt_tag = 0;   // GantryDetectorTilt (0018,1120)
    bool lossy = false;
    std::string pixel_problem;  // non-empty: the pixels cannot be decoded (why)
    int bits_allocated = 0, bits_stored = 0, high_bit = 0, pixel_representation = 0, samples = 1;
    int rows = 0, cols = 0, frames = 1;
    std::vector<Frame> images;
};

// Reads the header of `file`. Returns false with `reason` when the file is readable but holds no image
// (or is not DICOM at all); the reason then names no file.
bool readHeader(const std::filesystem::path& file, FileHeader& header, std::string& reason);

// Decodes every frame of a file to HU (rescale applied, rounded, clamped to int16). Throws ConfigError
// naming the file. `clipped` counts values clamped to the int16 range.
std::vector<std::vector<std::int16_t>> decodeFrames(const FileHeader& header, std::size_t& clipped);

// How a set of frames becomes a regular volume.
struct Plan {
    std::string refusal;
    std::vector<std::size_t> order;  // frames kept, in slice order
    Eigen::Vector3i dims = Eigen::Vector3i::Zero();
    Eigen::Vector3d spacing = Eigen::Vector3d::Ones(), origin = Eigen::Vector3d::Zero();
    Eigen::Matrix3d direction = Eigen::Matrix3d::Identity();
    bool resample = false;
    double tilt_deg = 0, min_gap = 0, max_gap = 0;
    // The slice positions against a regular grid (see planGeometry): how far the worst slice lies from
    // the best-fitting regular grid along the normal and in plane, and how far the stored precision of
    // IPP / IOP lets it lie.
    double departure_normal = 0, departure_in_plane = 0, tolerance_normal = 0, tolerance_in_plane = 0;
    std::vector<std::string> warnings;
    // For resampling: per kept frame, its distance along the normal and its in-plane offset (mm along
    // row_dir, col_dir) from the first kept frame; and the grid's in-plane start.
    std::vector<double> d;
    std::vector<Eigen::Vector2d> offset;
    double u0 = 0, v0 = 0;
};

Plan planGeometry(const std::vector<Frame>& frames, const LoadOptions& options, double gantry_tilt_tag);

// Resamples the kept slices (plan.order, each rows x cols, i fastest) onto the plan's grid;
// points outside the slices get `pad`.
std::vector<std::int16_t> resample(const Plan& plan, const std::vector<const std::int16_t*>& slices, int rows,
                                   int cols, double row_spacing, double col_spacing, std::int16_t pad);

}  // namespace trident::dicom::detail
