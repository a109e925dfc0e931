#pragma once
// Per-camera and rig statistics of a GenICam frame source, with their JSON and text forms (for the
// shell's status line and for the plugin's statistics file). Aravis-free.
#include <cstdint>
#include <string>
#include <vector>

namespace trident::genicam {

struct CameraStatistics {
    std::string name;
    std::string device;  // the Aravis device id once connected ("Basler-22012345"), else empty
    std::string state;   // "connecting", "streaming", "reconnecting", "stopped"
    std::uint64_t frames_received = 0;   // complete frames from the camera
    std::uint64_t frames_delivered = 0;  // handed out in a frame set
    std::uint64_t frames_dropped = 0;    // buffers the camera or the link failed (incomplete, timeout)
    std::uint64_t frames_missed = 0;     // while online, no frame for a set that was closed
    std::uint64_t frames_discarded = 0;  // received but not delivered (set dropped, overflowed, too late)
    std::uint64_t id_resyncs = 0;        // frame id did not follow the trigger index
    std::uint64_t connects = 0;          // successful connections (the first one included)
    std::uint64_t reconnects = 0;        // connections after a loss
    std::uint64_t connect_failures = 0;  // failed attempts
    double latency_ms_mean = 0.0;  // frame time -> handed out by grab(), over delivered frames
    double latency_ms_max = 0.0;
    double skew_ms_mean = 0.0;  // |frame time - median time of its set|
    double skew_ms_max = 0.0;
    double last_outage_s = 0.0;  // from the loss being noticed to the first frame after reconnecting
    std::string last_error;
};

struct RigStatistics {
    double uptime_s = 0.0;
    std::uint64_t sets_delivered = 0;
    std::uint64_t sets_complete = 0;
    std::uint64_t sets_incomplete = 0;  // delivered with MISSING cameras
    std::uint64_t sets_dropped = 0;     // fewer than min_cameras
    std::uint64_t sets_overflowed = 0;  // discarded because the consumer was too slow
    std::vector<CameraStatistics> cameras;
};

// One JSON object: {"uptime_s", "sets": {"delivered", "complete", "incomplete", "dropped",
// "overflowed"}, "cameras": [{"name", "device", "state", "frames": {"received", "delivered",
// "dropped", "missed", "discarded"}, "id_resyncs", "connects", "reconnects", "connect_failures",
// "latency_ms": {"mean", "max"}, "skew_ms": {"mean", "max"}, "last_outage_s", "last_error"}]}.
std::string toJson(const RigStatistics& stats);
// One line: "sets 300 (2 incomplete, 0 dropped) | left streaming 300 fr, 0 drop, lat 4.1/9.0 ms, skew 0.02 ms | ..."
std::string summaryLine(const RigStatistics& stats);

}  // namespace trident::genicam
