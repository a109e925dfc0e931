// simulated_tracker: the pose-level simulator (core/simulation) as a tracker device.
#include <thread>

#include "trident/sdk/sdk.hpp"
#include "trident/simulation/pose_simulator.hpp"

namespace {

class SimulatedTracker final : public trident::TrackerDevice {
public:
    void configure(const trident::PluginConfig& config, const std::vector<trident::ToolDefinition>& tools) override {
        simulator_.emplace(trident::simulation::parsePoseSimulatorSettings(config, tools));
    }

    void start() override {
        if (!simulator_) throw trident::DeviceError("simulated_tracker: start() before configure()");
        start_ = trident::SteadyClock::now();
        next_ = 0;
        running_ = true;
    }

    void stop() override { running_ = false; }

    std::optional<trident::TrackingFrame> nextFrame(std::chrono::milliseconds timeout) override {
        if (!running_) throw trident::DeviceError("simulated_tracker: nextFrame() while stopped");
        const auto& s = simulator_->settings();
        const auto due = start_ + std::chrono::duration_cast<trident::SteadyClock::duration>(
                                      std::chrono::duration<double>(static_cast<double>(next_) / s.rate_hz));
        if (s.realtime) {
            if (due > trident::SteadyClock::now() + timeout) {
                std::this_thread::sleep_for(timeout);
                return std::nullopt;
            }
            std::this_thread::sleep_until(due);
        }
        trident::TrackingFrame f = simulator_->frame(next_);
        f.timestamp.time = s.realtime ? due : trident::SteadyClock::now();
        ++next_;
        return f;
    }

    double nominalRateHz() const override { return simulator_ ? simulator_->settings().rate_hz : 0.0; }

private:
    std::optional<trident::simulation::PoseSimulator> simulator_;
    trident::SteadyClock::time_point start_{};
    std::uint64_t next_ = 0;
    bool running_ = false;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"simulated_tracker", "0.1.0",
                  "Simulated tracker: scripted tool motion with pose noise and dropouts, seeded"};
    d.factories.tracker = trident::makeFactory<trident::TrackerDevice, SimulatedTracker>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
