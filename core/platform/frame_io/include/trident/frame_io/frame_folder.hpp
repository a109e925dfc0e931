#pragma once
// Frame triplets on disk (BRIEF section 4): a folder of NNNNNN_<camera>.png, 8- or 16-bit
// greyscale; a missing file means that camera gave no frame for that index.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "trident/sdk/image.hpp"

namespace trident::frame_io {

// Reads one greyscale PNG (or any format OpenCV reads); throws ConfigError naming the file when it
// cannot be read or is not single-channel 8/16-bit.
Image readImage(const std::filesystem::path& file);
void writeImage(const std::filesystem::path& file, const Image& image);

// The frame indices present in a folder (any camera), sorted; throws ConfigError if it is no folder.
std::vector<std::uint64_t> listFrameIndices(const std::filesystem::path& dir);

std::filesystem::path framePath(const std::filesystem::path& dir, std::uint64_t index, const std::string& camera);

// Optional beside the images: timing.csv, one row "frame,camera,trigger_index,timestamp_us" per
// image written, so that a replay sees the cameras' own trigger indices and timestamps (and so
// DESYNC). The timestamps are the recorder's steady clock in µs; only their differences count.
inline constexpr const char* kTimingFile = "timing.csv";
struct CameraTiming {
    std::uint64_t trigger_index = 0;
    std::int64_t timestamp_us = 0;
    std::size_t line = 0;  // in timing.csv
};
using FrameTiming = std::map<std::pair<std::uint64_t, std::string>, CameraTiming>;  // (frame, camera)

// The folder's timing.csv, or nullopt when it has none; a bad or repeated row is a ConfigError
// naming the file and line.
std::optional<FrameTiming> loadTiming(const std::filesystem::path& dir);

// One triplet: each camera's frame, MISSING (file absent or unreadable, with `error` saying which
// and why) or OK. An image whose size differs from `expected_size` (when given) is MISSING too.
// With `timing`, each camera carries its recorded trigger index and timestamp; an image without a
// timing row is MISSING, since its synchronisation is unknown.
FrameSet readTriplet(const std::filesystem::path& dir, std::uint64_t index, const std::vector<std::string>& cameras,
                     const std::map<std::string, std::pair<int, int>>& expected_size = {},
                     const std::optional<FrameTiming>& timing = std::nullopt);
// Writes the cameras that have an image, and appends their rows to timing.csv.
void writeTriplet(const std::filesystem::path& dir, const FrameSet& frames);

}  // namespace trident::frame_io
