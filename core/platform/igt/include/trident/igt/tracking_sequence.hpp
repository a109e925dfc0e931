#pragma once
// Tracking frames <-> PLUS sequence frames, tool poses relative to a reference, and the pose lists
// that instrument calibration (pivot) and registration take from a recording.
#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "trident/igt/sequence_file.hpp"
#include "trident/igt/touch_detector.hpp"
#include "trident/instrument_calibration/pose_io.hpp"
#include "trident/sdk/tracker.hpp"

namespace trident::igt {

// The name PLUS and Slicer give the tracker (world) frame.
inline constexpr const char* kTrackerName = "Tracker";

// "<tool>To<reference>", e.g. "handpieceToTracker".
std::string transformName(const std::string& tool, const std::string& reference);

// One tool's pose in the frame of a reference.
struct RelativePose {
    std::string tool;
    std::string name;  // transform name, "<tool>To<reference>"
    ToolStatus status = ToolStatus::MISSING;
    std::optional<Eigen::Isometry3d> pose;  // tool -> reference, mm
    std::optional<double> fre_mm;
};

// Each tool of `frame` relative to the tracker (reference_tool empty: "<tool>To<tracker_name>") or to
// the tool `reference_tool`. Relative to a tool, the reference itself is given as
// "<reference>To<tracker_name>", and another tool's status is its own when both are usable, else
// the status that is not usable (the tool's, or else the reference's); a pose is given when both
// have one.
std::vector<RelativePose> relativePoses(const TrackingFrame& frame, const std::string& reference_tool,
                                        const std::string& tracker_name = kTrackerName);

struct RecordOptions {
    std::string tracker_name = kTrackerName;  // "<tool>To<tracker_name>" for every tool
    std::string reference_tool;               // when set, "<tool>To<reference_tool>" too
};

// A tracking frame as a sequence frame at time `timestamp_s` (seconds since the recording began).
SequenceFrame toSequenceFrame(const TrackingFrame& frame, double timestamp_s, const RecordOptions& options = {});

// Which transform of a file plays which tool.
struct ReplayTool {
    std::string tool;       // Trident tool name (ToolPose::name, frame "<tool>" -> "tracker")
    std::string transform;  // transform name in the file, "<X>To<Tracker>"
};

// A sequence frame as a tracking frame (timestamp left at its default; the caller sets it). The
// status is Trident's TransformToolStatus when the file has it, else from PLUS: OK -> OK,
// MISSING -> MISSING, INVALID -> BAD_FIT. A frame without the transform gives MISSING.
TrackingFrame toTrackingFrame(const SequenceFrame& frame, const std::vector<ReplayTool>& tools);

// One tool's poses from a sequence file, as instrument calibration and registration take them.
struct ToolPoseRecording {
    std::filesystem::path file;
    std::string transform_name;  // resolved transform, or "<tool>ToTracker + <reference>ToTracker" when composed
    std::vector<instrument_calibration::PoseSample> samples;  // tool -> reference; source "file.mha:LINE"
    std::vector<double> timestamps_s;                         // parallel to samples
    std::vector<ToolStatus> statuses;                         // parallel to samples
    std::size_t frames = 0;                                   // frames in the file
    std::size_t skipped = 0;                                  // frames whose status was not OK
    std::map<std::string, std::size_t> skipped_by_status;     // "MISSING" -> 12, ...

    std::vector<Eigen::Isometry3d> poses() const { return instrument_calibration::posesOf(samples); }
    // "1151 of 1200 frames used (handpieceToTracker); 49 skipped: MISSING 40, INVALID 9"
    std::string summary() const;
};

struct ToolPoseOptions {
    // Tracker name or a tool name: poses are tool -> reference. Relative to a tool, the file's
    // "<tool>To<reference>" transform is used, or else it is composed from both "...To<Tracker>".
    std::string reference = kTrackerName;
    // Also skip frames that PLUS calls OK but whose Trident status is DEGRADED or PARTIALLY_VISIBLE.
    bool strict_ok = false;
    double max_orthonormality_error = 1e-3;  // as instrument_calibration::PoseReadOptions
};

// Reads `file` and returns the poses of `tool` ("Stylus" -> "StylusToTracker"; a full transform name
// such as "StylusToReference" is used as it is). Frames whose status is not OK are skipped and
// counted. A missing transform is a ConfigError listing the file's transforms; a bad rotation is a
// ConfigError naming the line; no usable frame at all is a ConfigError.
ToolPoseRecording readToolPoses(const std::filesystem::path& file, const std::string& tool,
                                const ToolPoseOptions& options = {});

// Touches of a pointer from a recording (the detector and its method: touch_detector.hpp). The tip
// is `tip_mm` in the pointer's tool frame; each sample's tip, pose * tip_mm, is in the recording's
// reference frame, with the sample's "file.mha:LINE" as source. Frames skipped for their status
// are gaps in time, so a dropout longer than options.max_gap_s ends a touch.
TouchDetection detectTouches(const ToolPoseRecording& recording, const Eigen::Vector3d& tip_mm,
                             const TouchOptions& options = {});

}  // namespace trident::igt
