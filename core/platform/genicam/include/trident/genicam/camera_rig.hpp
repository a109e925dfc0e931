#pragma once
// A rig of GenICam cameras (USB3 Vision or GigE Vision, through Aravis) delivering synchronised
// frame sets. Each camera runs in its own thread: it finds and opens the camera, configures it
// (pixel format, exposure, gain, trigger), streams into a buffer pool sized for the rate, and
// reconnects by itself after a loss. Frames go through the TripletAssembler. Aravis stays out of
// this header.
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "trident/genicam/settings.hpp"
#include "trident/genicam/statistics.hpp"
#include "trident/sdk/image.hpp"

namespace trident::genicam {

// One camera found on the buses.
struct DeviceInfo {
    std::string id;  // Aravis device id, e.g. "Basler-22012345"
    std::string vendor, model, serial, address, protocol;
};

// Every GenICam camera Aravis finds now (USB3 Vision, GigE Vision on every interface).
std::vector<DeviceInfo> listDevices();

class CameraRig {
public:
    explicit CameraRig(RigSettings settings);
    ~CameraRig();  // stops
    CameraRig(const CameraRig&) = delete;
    CameraRig& operator=(const CameraRig&) = delete;

    const RigSettings& settings() const;
    std::vector<std::string> cameraNames() const;

    // Starts one thread per camera. It returns at once: the cameras connect in the background, and
    // a camera that cannot be opened is MISSING (with the reason) and tried again every
    // reconnect_interval_ms.
    void start();
    void stop();
    bool running() const;

    // The next synchronised set, waiting up to `timeout`.
    std::optional<FrameSet> grab(std::chrono::milliseconds timeout);

    RigStatistics statistics() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace trident::genicam
