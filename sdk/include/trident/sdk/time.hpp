#pragma once
// Timestamps: steady clock time plus the trigger / frame index.
#include <chrono>
#include <cstdint>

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

}  // namespace trident
