// A tracker plugin for the navigation engine's stall test: frames at about 200 Hz, then, from the twentieth
// frame on, one nextFrame call that does not return for 1.5 s (a driver stuck in a blocking read), then
// frames again.
#include <thread>

#include "trident/sdk/sdk.hpp"

namespace {

class StallingTracker final : public trident::TrackerDevice {
public:
    void configure(const trident::PluginConfig&, const std::vector<trident::ToolDefinition>&) override {}
    void start() override {}
    void stop() override {}
    std::optional<trident::TrackingFrame> nextFrame(std::chrono::milliseconds) override {
        std::this_thread::sleep_for(index_ == 20 ? std::chrono::milliseconds(1500) : std::chrono::milliseconds(5));
        trident::TrackingFrame f;
        f.timestamp = trident::now(index_++);
        f.cameras = {{"left", trident::CameraStatus::OK}, {"middle", trident::CameraStatus::OK},
                     {"right", trident::CameraStatus::OK}};
        return f;
    }
    double nominalRateHz() const override { return 200.0; }

private:
    std::uint64_t index_ = 0;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"stalling_fixture", "1.0.0", "A tracker whose nextFrame blocks for 1.5 s once"};
    d.factories.tracker = trident::makeFactory<trident::TrackerDevice, StallingTracker>();
    return d;
}

}  // namespace
TRIDENT_PLUGIN(describe)
