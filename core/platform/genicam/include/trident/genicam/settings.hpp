#pragma once
// Settings of a GenICam camera rig (docs/hardware.md, "Site configuration"), and their validated
// reading from JSON: every error names the field.
#include <optional>
#include <string>
#include <vector>

#include "trident/config/json_reader.hpp"
#include "trident/genicam/pixels.hpp"
#include "trident/genicam/triplet_assembler.hpp"

namespace trident::genicam {

// How a camera is found: by serial number (USB3 Vision and GigE Vision), by Aravis device id
// ("<vendor>-<serial>", as `arv-tool-0.8` lists it) or by address (a GigE Vision camera's IP).
enum class Selector { SerialNumber, DeviceId, Address };

enum class TriggerMode {
    Hardware,  // TriggerSelector FrameStart, TriggerMode On, TriggerSource <line>, TriggerActivation <edge>
    Software,  // TriggerMode On, TriggerSource Software; the host sends TriggerSoftware to every camera at
               // rate_hz, on the instants k / rate_hz of the host clock (cameras without trigger wiring:
               // synchronised to the host's scheduling, about a millisecond, not to a shared line)
    FreeRun,   // triggers cleared, AcquisitionFrameRate = rate_hz (bench tests only: no synchronisation)
};

// Which clock a frame's time comes from.
enum class TimestampSource {
    Device,  // each camera's own clock, aligned to the host by its shortest transfer delay
    Shared,  // the cameras share one clock (PTP-synchronised GigE Vision, fake cameras on one host)
    Host,    // the host's time of reception (no device clock needed; adds transfer jitter)
};

struct CameraSettings {
    std::string name;  // "left", "middle", "right"
    Selector selector = Selector::SerialNumber;
    std::string id;    // the serial number, device id or address
    // Per-camera overrides of the rig's values.
    std::optional<double> exposure_us;
    std::optional<double> gain_db;
    std::optional<std::string> trigger_source;
};

struct RigSettings {
    std::vector<CameraSettings> cameras;
    SensorFormat pixel_format = SensorFormat::Mono8;
    std::optional<double> exposure_us;  // unset: left as the camera has it
    std::optional<double> gain_db;
    TriggerMode trigger = TriggerMode::Hardware;
    std::string trigger_source = "Line1";
    std::string trigger_activation = "RisingEdge";
    double rate_hz = 30.0;  // the trigger rate (hardware, software) or the frame rate (free run)
    int buffers = 0;        // per camera; 0 = sized for the rate (bufferCount())
    TimestampSource timestamps = TimestampSource::Device;
    double tolerance_ms = 2.0;
    double max_wait_ms = 0.0;  // 0 = 1.5 periods, at least 20 ms
    int min_cameras = 2;
    std::size_t queue_capacity = 4;
    double reconnect_interval_ms = 1000.0;
    double stall_timeout_ms = 0.0;  // 0 = 10 periods, at least 1000 ms
    std::optional<int> packet_size;  // GigE Vision stream packet size (bytes); unset: the camera's
    std::string features;            // further GenICam features, "Name=value Name=value", set last

    int bufferCount() const;           // buffers, or enough for 0.25 s of frames (at least 4)
    double maxWaitMs() const;
    double stallTimeoutMs() const;
    AssemblerSettings assemblerSettings() const;
};

// Reads the frame source parameters:
// {"cameras": [{"name", "serial" | "device_id" | "address", "exposure_us", "gain_db", "trigger_source"}, ...],
//  "pixel_format": "Mono8" | "Mono10" | "Mono12" | "Mono12Packed" | "Mono12p" | "Mono16",
//  "exposure_us", "gain_db", "rate_hz",
//  "trigger": {"mode": "hardware" | "software" | "free_run", "source": "Line1", "activation": "RisingEdge"},
//  "buffers", "timestamps": "device" | "shared" | "host", "tolerance_ms", "max_wait_ms",
//  "min_cameras", "queue_capacity", "reconnect_interval_ms", "stall_timeout_ms", "packet_size",
//  "features": {"Name": value, ...}}.
// `extra_keys` are further keys the caller reads itself. Throws ConfigError naming the field.
RigSettings readRigSettings(const config::JsonReader& root, const std::vector<std::string>& extra_keys = {});

}  // namespace trident::genicam
