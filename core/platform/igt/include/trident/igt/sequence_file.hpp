#pragma once
// PLUS toolkit sequence files: a MetaImage header (.mha / .mhd) whose per-frame fields carry the
// tracking data, as PLUS and 3D Slicer's Sequences module read them:
//
//   ObjectType = Image
//   NDims = 3
//   ...
//   DimSize = 0 0 <frames>               tracking only: frames of 0 x 0 images
//   Seq_Frame0000_FrameNumber = 17
//   Seq_Frame0000_Timestamp = 0.016667   seconds
//   Seq_Frame0000_UnfilteredTimestamp = 0.016667
//   Seq_Frame0000_handpieceToTrackerTransform = <16 numbers, row-major 4x4, mm>
//   Seq_Frame0000_handpieceToTrackerTransformStatus = OK | MISSING | INVALID
//   Seq_Frame0000_ImageStatus = INVALID
//   ElementDataFile = LOCAL              last line; image bytes (if any) follow it
//
// Trident adds fields that PLUS and Slicer keep as custom frame fields and otherwise ignore:
//   Seq_FrameNNNN_<Name>TransformToolStatus = <Trident ToolStatus>   (DEGRADED, BAD_FIT, ...)
//   Seq_FrameNNNN_<Name>TransformPose = NONE                        (no pose was computed)
//   Seq_FrameNNNN_<Name>TransformFreMm = <mm>
//   Seq_FrameNNNN_CameraStatus = left:OK middle:OK right:BLOCKED
//
// Every reading error is a trident::ConfigError whose where() is "file:line" and whose message says
// what was expected and what was found.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "trident/sdk/status.hpp"

namespace trident::igt {

// A transform status as PLUS writes it.
enum class PlusStatus { OK, MISSING, INVALID };
std::string_view toString(PlusStatus s);
// PLUS's names: OK, MISSING, INVALID, and the other PLUS tool states (OUT_OF_VIEW -> MISSING,
// OUT_OF_VOLUME, REQ_TIMEOUT, ... -> INVALID); nullopt for anything else.
std::optional<PlusStatus> plusStatusFromString(std::string_view s);
// The PLUS status Trident writes for a tool status: usable -> OK, MISSING -> MISSING, others -> INVALID.
PlusStatus plusStatusOf(ToolStatus s);

struct SequenceTransform {
    Eigen::Isometry3d matrix = Eigen::Isometry3d::Identity();  // from -> to, mm
    PlusStatus status = PlusStatus::OK;
    std::optional<ToolStatus> tool_status;  // Trident's field, when present
    bool has_pose = true;                   // false when Trident wrote "…TransformPose = NONE"
    std::optional<double> fre_mm;
    std::size_t line = 0;  // line of the transform field
};

struct SequenceFrame {
    std::size_t index = 0;                     // NNNN of Seq_FrameNNNN
    std::optional<std::uint64_t> frame_number;  // FrameNumber field
    double timestamp_s = 0.0;
    std::optional<double> unfiltered_timestamp_s;
    std::map<std::string, SequenceTransform> transforms;  // by name without "Transform": "handpieceToTracker"
    std::map<std::string, CameraStatus> cameras;          // Trident's CameraStatus field
    std::string image_status;                             // ImageStatus field ("" when absent)
    std::map<std::string, std::string> other_fields;      // every other frame field, verbatim
    std::size_t line = 0;                                 // first line of the frame's fields
};

struct Sequence {
    std::filesystem::path file;
    std::vector<std::pair<std::string, std::string>> header;  // non-frame fields in file order
    std::array<std::int64_t, 3> dim_size{0, 0, 0};
    std::string element_data_file;  // "LOCAL", "NONE", or a file name
    std::vector<SequenceFrame> frames;  // in frame order

    // Every transform name any frame carries, sorted.
    std::vector<std::string> transformNames() const;
    std::optional<std::string> headerValue(const std::string& key) const;
};

// Reads a sequence file's header and frame fields. Image data after "ElementDataFile = LOCAL" is
// checked for presence (a truncated file is an error) but not loaded.
Sequence readSequence(const std::filesystem::path& file);

struct SequenceWriterOptions {
    // Extra header fields (e.g. {"TridentSite", "lab"}), written before the frames.
    std::vector<std::pair<std::string, std::string>> header;
    // Flush the file after every frame (a crash loses at most the frame being written).
    bool flush_each_frame = false;
};

// Writes a tracking-only sequence file frame by frame: the header first, each frame's fields as it
// comes, and "DimSize = 0 0 N" patched and "ElementDataFile = LOCAL" appended by close(). A file that
// was never closed (crash) is refused by readSequence as truncated, naming its last line.
class SequenceWriter {
public:
    SequenceWriter(const std::filesystem::path& file, SequenceWriterOptions options = {});
    ~SequenceWriter();
    SequenceWriter(const SequenceWriter&) = delete;
    SequenceWriter& operator=(const SequenceWriter&) = delete;

    // Appends one frame; its index is the number of frames written so far. When the write fails (a full
    // disk), the file is cut back to its last complete frame and finished, readable, and ConfigError says
    // how many frames it keeps; the writer is closed then.
    void append(const SequenceFrame& frame);
    void close();
    std::size_t frames() const { return frames_; }
    const std::filesystem::path& file() const { return file_; }

private:
    std::filesystem::path file_;
    SequenceWriterOptions options_;
    std::ofstream out_;
    void finish(std::size_t frames);
    std::size_t salvage();

    std::streampos dim_pos_{};
    std::size_t frames_ = 0;
    std::streamoff header_end_ = 0;  // where the frames begin
    bool closed_ = false;
};

// "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" with full double precision.
std::string formatMatrix(const Eigen::Isometry3d& m);

}  // namespace trident::igt
