#pragma once
// Groups the frames of several free-running or hardware-triggered cameras into synchronised sets
// (triplets on the trinocular rig). Aravis-free: it sees only frame ids, timestamps and images, so
// it is unit-testable with synthetic timestamps.
//
// Rules (docs/hardware.md, "How frames become triplets"):
// - Frames are grouped by timestamp: a frame joins the open set whose time is within
//   `tolerance_ms` of its own and that has no frame of that camera yet; otherwise it opens a set.
//   Each camera delivers its frames in time order.
// - A set closes as soon as every online camera is either in it or has delivered a later frame, or
//   when `max_wait_ms` has passed since its first frame arrived (a camera that went silent).
// - A closed set with every configured camera is complete. One with at least `min_cameras` frames
//   is delivered with the absent cameras MISSING (and counted as incomplete). One with fewer is
//   dropped and counted.
// - Every set gets one trigger index, the same for all its cameras: the index that the cameras'
//   frame ids predict (by majority, each camera's id counted from its previous set), or else the
//   previous index plus the number of periods elapsed. A camera whose id disagrees is re-synced
//   and counted (a missed trigger, a restarted or wrapped counter).
// - At most `queue_capacity` closed sets wait to be taken; beyond that the oldest is discarded.
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "trident/sdk/image.hpp"
#include "trident/sdk/time.hpp"

namespace trident::genicam {

struct AssemblerSettings {
    std::vector<std::string> cameras;  // names, in configuration order
    double rate_hz = 30.0;             // nominal trigger or frame rate
    double tolerance_ms = 2.0;         // largest |t_frame - t_set| within a set; < half the period
    double max_wait_ms = 50.0;         // how long a set waits for a late camera after its first frame
    int min_cameras = 2;               // fewer frames than this: the set is dropped
    std::size_t queue_capacity = 4;    // closed sets waiting for the consumer

    // Empty when valid, else what is wrong (for ConfigError messages).
    std::string validate() const;
};

struct IncomingFrame {
    std::size_t camera = 0;          // index into AssemblerSettings::cameras
    std::uint64_t frame_id = 0;      // the device's frame (block) id
    SteadyClock::time_point time{};  // exposure time on the host's steady clock (grouping key)
    SteadyClock::time_point arrival{};  // when the host received it (for max_wait_ms)
    Image image;
};

struct AssemblerCameraCounters {
    std::uint64_t received = 0;    // frames pushed
    std::uint64_t delivered = 0;   // frames handed out in a set
    std::uint64_t missed = 0;      // online, but no frame in a closed set
    std::uint64_t discarded = 0;   // frames in a dropped or overflowed set, or too late for theirs
    std::uint64_t late = 0;        // of those: arrived after their set had closed
    std::uint64_t id_resyncs = 0;  // frame id disagreed with the set's trigger index
    // |t_frame - median of its set|, over delivered frames.
    double skew_ms_sum = 0.0;
    double skew_ms_max = 0.0;
    std::uint64_t skew_count = 0;
};

struct AssemblerCounters {
    std::uint64_t sets_complete = 0;    // every camera present
    std::uint64_t sets_incomplete = 0;  // delivered with MISSING cameras
    std::uint64_t sets_dropped = 0;     // fewer than min_cameras
    std::uint64_t sets_overflowed = 0;  // closed but discarded because the consumer was too slow
    std::vector<AssemblerCameraCounters> cameras;
};

class TripletAssembler {
public:
    explicit TripletAssembler(AssemblerSettings settings);  // throws std::invalid_argument if invalid

    const AssemblerSettings& settings() const { return settings_; }

    // An offline camera is not waited for; its entry in every set says `reason`. Going offline
    // closes the sets that only waited for it. Cameras start online.
    void setOnline(std::size_t camera, bool online, const std::string& reason = {});
    bool online(std::size_t camera) const { return cams_.at(camera).online; }
    std::size_t onlineCount() const;

    // Adds a frame; may close sets.
    void push(IncomingFrame frame);
    // Closes the sets whose wait has expired at `now`.
    void poll(SteadyClock::time_point now);
    // When the oldest open set expires (for a consumer that waits), if there is one.
    std::optional<SteadyClock::time_point> nextDeadline() const;

    // The oldest closed set, if any.
    std::optional<FrameSet> pop();
    std::size_t ready() const { return ready_.size(); }
    std::size_t open() const { return open_.size(); }

    const AssemblerCounters& counters() const { return counters_; }
    // Forgets the open and ready sets and the frame id history (counters are kept).
    void reset();

private:
    struct OpenSet {
        SteadyClock::time_point time{};          // time of its first frame
        SteadyClock::time_point first_arrival{};
        std::vector<std::optional<IncomingFrame>> frames;  // per camera
        int count = 0;
    };
    struct CameraState {
        bool online = true;
        std::string offline_reason;
        std::optional<SteadyClock::time_point> last_time;  // latest frame time pushed
        std::optional<std::uint64_t> last_frame_id;        // of its latest delivered set
        std::uint64_t last_index = 0;
    };

    bool isFinal(const OpenSet& set) const;
    void closeFinalSets();
    void close(OpenSet set);
    std::uint64_t assignIndex(const OpenSet& set);

    AssemblerSettings settings_;
    std::vector<CameraState> cams_;
    std::deque<OpenSet> open_;  // in time order
    std::deque<FrameSet> ready_;
    std::optional<SteadyClock::time_point> last_closed_time_;
    std::optional<std::uint64_t> last_index_;
    SteadyClock::time_point last_index_time_{};
    AssemblerCounters counters_;
};

// Maps a device clock (ns) to the host's steady clock: offset = the smallest (arrival - device)
// delay seen over a sliding window, i.e. device time plus the shortest transfer delay. Follows slow
// clock drift; jumps in the device clock (a camera restarted: back by > 1 s, ahead by > 1 min) reset it.
// One mapper may serve several cameras that share a clock (frames then come slightly out of order).
class ClockMapper {
public:
    // After `warmup` frames the offset in use moves towards the estimate by at most `max_step_ns`
    // per frame (0: no limit), so that frames of one trigger, mapped a moment apart, stay together.
    explicit ClockMapper(std::size_t window = 128, std::int64_t max_step_ns = 0, std::size_t warmup = 8)
        : window_(window), max_step_ns_(max_step_ns), warmup_(warmup) {}
    // Records one frame and returns its device time on the host clock.
    SteadyClock::time_point map(std::int64_t device_ns, SteadyClock::time_point arrival);
    void reset();

private:
    std::size_t window_;
    std::int64_t max_step_ns_;
    std::size_t warmup_;
    std::size_t seen_ = 0;   // in the current window
    std::size_t total_ = 0;  // since the last reset
    std::optional<std::int64_t> estimate_ns_;  // smallest delay, windowed
    std::optional<std::int64_t> next_ns_;      // minimum of the current window
    std::int64_t used_ns_ = 0;                 // the offset applied
    std::optional<std::int64_t> last_device_ns_;
};

}  // namespace trident::genicam
