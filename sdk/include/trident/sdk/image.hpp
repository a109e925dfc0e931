#pragma once
// Greyscale camera images and synchronised multi-camera frame sets.
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "trident/sdk/config.hpp"
#include "trident/sdk/status.hpp"
#include "trident/sdk/time.hpp"

namespace trident {

enum class PixelFormat { Mono8, Mono16 };

struct Image {
    int width = 0;
    int height = 0;
    PixelFormat format = PixelFormat::Mono8;
    std::vector<std::uint8_t> bytes;  // row-major, no padding; Mono16 is native-endian

    int bytesPerPixel() const { return format == PixelFormat::Mono8 ? 1 : 2; }
    bool empty() const { return width <= 0 || height <= 0 || bytes.empty(); }
};

struct CameraFrame {
    CameraStatus status = CameraStatus::MISSING;
    std::uint64_t trigger_index = 0;
    Timestamp timestamp;
    std::optional<Image> image;  // absent when the camera gave no frame
    std::string error;           // why there is no usable image, when there is none
};

struct FrameSet {
    std::uint64_t trigger_index = 0;
    std::map<std::string, CameraFrame> cameras;  // by camera name: "left", "middle", "right"
};

// What a camera of a frame source has delivered so far (for the shell's status output); sources that do
// not count leave the list empty.
struct CameraStatistics {
    std::string camera;
    std::string state;                  // e.g. "streaming", "reconnecting"
    std::uint64_t frames_received = 0;  // complete frames from the camera
    std::uint64_t frames_delivered = 0;  // handed out in a frame set
    std::uint64_t frames_dropped = 0;    // lost by the camera or the link
    std::uint64_t frames_missed = 0;     // no frame for a set that was closed
    std::uint64_t reconnects = 0;
    double latency_ms_mean = 0.0;  // frame time -> handed out
    double latency_ms_max = 0.0;
    double skew_ms_mean = 0.0;  // |frame time - the set's time|
    double skew_ms_max = 0.0;
};

class FrameSource {
public:
    virtual ~FrameSource() = default;
    virtual void configure(const PluginConfig& config) = 0;
    virtual std::vector<std::string> cameraNames() const = 0;
    virtual void start() = 0;
    virtual void stop() = 0;
    // Waits up to `timeout` for the next synchronised set; nullopt on timeout or end of stream.
    virtual std::optional<FrameSet> grab(std::chrono::milliseconds timeout) = 0;
    // Per-camera statistics; called from the shell's thread while grab() may run on another.
    virtual std::vector<CameraStatistics> statistics() const { return {}; }
};

}  // namespace trident
