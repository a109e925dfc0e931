#pragma once
// Waiting for the engine's thread in its tests: a bounded poll, never a timing assertion.
#include <chrono>
#include <thread>

namespace trident::test {

template <typename Pred>
bool waitFor(Pred&& pred, std::chrono::milliseconds limit = std::chrono::milliseconds(5000)) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (!pred()) {
        if (std::chrono::steady_clock::now() > end) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
}

}  // namespace trident::test
