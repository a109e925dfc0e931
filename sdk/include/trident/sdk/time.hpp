#pragma once
// Timestamps: steady clock time plus the trigger / frame index.
#include <chrono>
#include <cstdint>
#include <thread>

namespace trident {

using SteadyClock = std::chrono::steady_clock;

struct Timestamp {
    SteadyClock::time_point time{};
    std::uint64_t frame_index = 0;

    double secondsSince(const Timestamp& earlier) const {
        return std::chrono::duration<double>(time - earlier.time).count();
    }
};

inline Timestamp now(std::uint64_t frame_index = 0) { return {SteadyClock::now(), frame_index}; }

// When frame `index` of a stream started at `start` is due at `rate_hz`.
inline SteadyClock::time_point dueTime(SteadyClock::time_point start, std::uint64_t index, double rate_hz) {
    return start + std::chrono::duration_cast<SteadyClock::duration>(
                       std::chrono::duration<double>(static_cast<double>(index) / rate_hz));
}

// For devices that pace their frames: sleeps until `due` and returns true, or, when `due` is more
// than `timeout` away, sleeps for `timeout` and returns false (the caller reports no frame yet).
inline bool waitUntilDue(SteadyClock::time_point due, std::chrono::milliseconds timeout) {
    if (due > SteadyClock::now() + timeout) {
        std::this_thread::sleep_for(timeout);
        return false;
    }
    std::this_thread::sleep_until(due);
    return true;
}

}  // namespace trident
