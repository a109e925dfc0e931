#pragma once
// The append-only navigation session log (JSON Lines) and its replay.
//
// Line 1: {"type": "session", "instrument": <instrument model file>, "reference_to_image": [16],
//          "reference_to_image_frames": ["reference", "image"] (absent in older logs: these),
//          "plan": {"entry_mm": [3], "apex_mm": [3]}, "options": {...}}
// Then one line per frame: {"type": "frame", "index", "t_ms" (since the first frame), "age_ms" (how old the
//   poses were when shown), "cameras": {name: status}, "tools": [{"name", "status", "pose": [16], "pose_frames":
//   [from, to], "fre_mm", "cameras_used"}], "state", "reason", "guidance": {...}, "alarms": [names]}
// and any {"type": "event", ...} lines. Each line is written with one write(2) on an O_APPEND descriptor, so a
// crash loses at most the frame in flight; `fsync` also forces it to disk.
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "trident/config/json_reader.hpp"
#include "trident/navigation/navigator.hpp"

namespace trident::navigation {

class SessionLogWriter {
public:
    SessionLogWriter(const std::filesystem::path& path, const Navigator& navigator, bool fsync = false);
    ~SessionLogWriter();
    SessionLogWriter(const SessionLogWriter&) = delete;
    SessionLogWriter& operator=(const SessionLogWriter&) = delete;

    // A failed write (a full disk) cuts the log back to its last complete line and throws DeviceError
    // saying after which frame it stopped; what was written before stays readable.
    void writeFrame(const TrackingFrame& frame, const NavigationFrame& guidance, double age_ms);
    void writeEvent(const kernel::Event& event);
    const std::filesystem::path& path() const { return path_; }

private:
    void writeLine(const config::Json& j);

    std::filesystem::path path_;
    int fd_ = -1;
    bool fsync_ = false;
    off_t written_ = 0;              // the size of the complete lines
    std::uint64_t frames_written_ = 0;
    std::optional<std::uint64_t> last_frame_;  // the index of the last frame written
    bool have_t0_ = false;
    SteadyClock::time_point t0_{};
};

struct LoggedFrame {
    TrackingFrame frame;
    double age_ms = 0.0;
    config::Json navigation;  // state, reason, guidance, alarms as logged
};

struct SessionLog {
    config::Json header;
    std::vector<LoggedFrame> frames;
    int truncated_lines = 0;  // an incomplete last line (a crash mid-write) is skipped and counted
};

// Throws ConfigError naming file:line for a malformed line (other than a truncated last one).
SessionLog readSessionLog(const std::filesystem::path& path);
// Rebuilds the navigator from the header.
Navigator navigatorFromLog(const SessionLog& log);
// The logged guidance of a frame, as the navigator produced it.
config::Json toJson(const NavigationFrame& frame);

struct ReplayResult {
    int frames = 0;
    int mismatches = 0;              // frames whose recomputed guidance differs from the log
    double max_abs_difference = 0.0;  // over every guidance value
    std::vector<std::string> first_differences;  // up to 10, "frame N: field logged X, replayed Y"
};
ReplayResult replay(const SessionLog& log);

}  // namespace trident::navigation
