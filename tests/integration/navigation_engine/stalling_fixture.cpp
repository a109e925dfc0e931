// A tracker plugin for the navigation engine's stall tests: frames at about 200 Hz, then one nextFrame call
// (frame `block_at`, default 20) that does not return for `block_ms` (default 1500; 0: never), as a driver
// stuck in a blocking read, then frames again.
#include <thread>

#include "trident/sdk/sdk.hpp"

namespace {

class StallingTracker final : public trident::TrackerDevice {
public:
    void configure(const trident::PluginConfig& config, const std::vector<trident::ToolDefinition>&) override {
        const trident::PluginParams params(config);
        block_at_ = static_cast<std::uint64_t>(params.root().optionalInteger("block_at", 20, 0, 1000000));
        block_ms_ = params.root().optionalInteger("block_ms", 1500, 0, 3600000);
    }
    void start() override {}
    void stop() override {}
    std::optional<trident::TrackingFrame> nextFrame(std::chrono::milliseconds) override {
        if (index_ == block_at_) {
            do std::this_thread::sleep_for(std::chrono::milliseconds(block_ms_ > 0 ? block_ms_ : 3600000));
            while (block_ms_ == 0);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        trident::TrackingFrame f;
        f.timestamp = trident::now(index_++);
        f.cameras = {{"left", trident::CameraStatus::OK}, {"middle", trident::CameraStatus::OK},
                     {"right", trident::CameraStatus::OK}};
        return f;
    }
    double nominalRateHz() const override { return 200.0; }

private:
    std::uint64_t index_ = 0;
    std::uint64_t block_at_ = 20;
    std::int64_t block_ms_ = 1500;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"stalling_fixture", "1.0.0", "A tracker whose nextFrame blocks once, for a while or for ever"};
    d.factories.tracker = trident::makeFactory<trident::TrackerDevice, StallingTracker>();
    return d;
}

}  // namespace
TRIDENT_PLUGIN(describe)
