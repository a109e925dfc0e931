#pragma once
// Tracker device interface: a source of tool poses with status and quality.
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "trident/sdk/config.hpp"
#include "trident/sdk/frames.hpp"
#include "trident/sdk/image.hpp"
#include "trident/sdk/status.hpp"
#include "trident/sdk/time.hpp"
#include "trident/sdk/tool.hpp"

namespace trident {

struct ToolPose {
    std::string name;
    ToolStatus status = ToolStatus::MISSING;
    // tool -> tracker; present whenever a pose was computed, even if its status is not usable.
    std::optional<RigidTransform> pose;
    std::optional<double> fre_mm;         // fiducial (marker) registration error of the fit
    std::vector<std::string> cameras_used;
    int markers_used = 0;
};

struct TrackingFrame {
    Timestamp timestamp;
    std::map<std::string, CameraStatus> cameras;  // empty for trackers without cameras
    std::vector<ToolPose> tools;
};

class ImageTracker;

class TrackerDevice {
public:
    virtual ~TrackerDevice() = default;

    // Called once before start(); throws ConfigError naming the field on bad parameters.
    virtual void configure(const PluginConfig& config, const std::vector<ToolDefinition>& tools) = 0;
    virtual void start() = 0;
    virtual void stop() = 0;
    // Waits up to `timeout` for the next frame; nullopt on timeout. Throws DeviceError on failure.
    virtual std::optional<TrackingFrame> nextFrame(std::chrono::milliseconds timeout) = 0;
    // Nominal frame rate, Hz (0 when unknown).
    virtual double nominalRateHz() const = 0;

    // A tracker that computes poses from camera images returns its ImageTracker side (itself).
    virtual ImageTracker* imageTracker() { return nullptr; }
};

// The camera side of a tracker that computes poses from images. The shell creates a frame source from
// the site's "frame_source" and attaches it after configure(), before start(); the tracker owns it then.
class ImageTracker {
public:
    virtual ~ImageTracker() = default;
    virtual void attachFrameSource(std::shared_ptr<FrameSource> source) = 0;
    // The attached frame source's per-camera statistics (FrameSource::statistics).
    virtual std::vector<CameraStatistics> cameraStatistics() const = 0;
};

}  // namespace trident
