#pragma once
// The trinocular tracking pipeline for one synchronised frame set: per-camera checks (missing,
// desynchronised, blocked, saturated), LED detection (full frame or ROI around the last poses),
// trinocular matching and triangulation, tool identification and pose, tool status.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "trident/camera/rig.hpp"
#include "trident/detection/detector.hpp"
#include "trident/matching/trinocular_matcher.hpp"
#include "trident/sdk/image.hpp"
#include "trident/sdk/tracker.hpp"

namespace trident::tracking {

struct PipelineSettings {
    detection::DetectionParams detection;
    matching::MatchSettings matching;
    bool roi_mode = false;               // search around the last poses' markers, full scan when lost
    bool opencv_detection = false;       // the OpenCV baseline detector (benchmarks only)
    double desync_tolerance_ms = 2.0;    // timestamp spread accepted within one set
    double identification_tolerance_mm = 1.0;  // inter-marker distance tolerance floor
};

struct CameraReport {
    CameraStatus status = CameraStatus::MISSING;
    std::string message;                        // why, when not OK
    std::vector<Eigen::Vector2d> detections;    // accepted blob centres (distorted px)
    std::vector<double> blob_radii;             // per detection: its blob's semi-major axis (px)
    bool full_scan = true;
};

struct PipelineFrame {
    TrackingFrame frame;                        // SDK view: timestamp, camera status, tool poses
    std::map<std::string, CameraReport> cameras;
    matching::MatchResult matches;
    std::vector<Eigen::Vector3d> points;        // triangulated points that are not hypotheses (world, mm)
    std::vector<std::string> messages;          // frame-level notes (e.g. "right camera blocked")
};

class TrinocularPipeline {
public:
    // Throws ConfigError when a tool set cannot be told apart by its distances.
    TrinocularPipeline(camera::CameraRig rig, std::vector<ToolDefinition> tools, PipelineSettings settings = {});
    ~TrinocularPipeline();
    TrinocularPipeline(TrinocularPipeline&&) noexcept;

    const camera::CameraRig& rig() const { return rig_; }
    const std::vector<ToolDefinition>& tools() const { return tools_; }
    const PipelineSettings& settings() const { return settings_; }

    PipelineFrame process(const FrameSet& frames);
    void reset();  // forget the last poses (the next ROI frame scans in full)

private:
    void checkCameras(const FrameSet& frames, PipelineFrame& out, std::vector<const Image*>& images) const;
    void detect(const std::vector<const Image*>& images, PipelineFrame& out);
    void identify(PipelineFrame& out);

    camera::CameraRig rig_;
    std::vector<ToolDefinition> tools_;
    PipelineSettings settings_;
    std::vector<detection::Detector> detectors_;
    std::map<std::string, Eigen::Isometry3d> last_poses_;
};

}  // namespace trident::tracking
