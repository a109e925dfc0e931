// A deliberately broken plugin for the navigation engine's tests: a tracker whose cable is cut after five
// frames (nextFrame throws) and a tracking sink that throws on its third frame.
#include <stdexcept>

#include "trident/sdk/sdk.hpp"

namespace {

class CutCableTracker final : public trident::TrackerDevice {
public:
    void configure(const trident::PluginConfig&, const std::vector<trident::ToolDefinition>&) override {}
    void start() override {}
    void stop() override {}
    std::optional<trident::TrackingFrame> nextFrame(std::chrono::milliseconds) override {
        if (index_ == 5) throw std::runtime_error("fixture: the cable was cut");
        trident::TrackingFrame f;
        f.timestamp = trident::now(index_++);
        f.cameras = {{"left", trident::CameraStatus::OK}, {"middle", trident::CameraStatus::OK},
                     {"right", trident::CameraStatus::OK}};
        return f;
    }
    double nominalRateHz() const override { return 0.0; }

private:
    std::uint64_t index_ = 0;
};

class ThrowingSink final : public trident::TrackingSink {
public:
    void configure(const trident::PluginConfig&, const std::vector<trident::ToolDefinition>&) override {}
    void start() override {}
    void stop() override {}
    void consume(const trident::TrackingFrame&) override {
        if (++frames_ == 3) throw std::runtime_error("fixture: the network is gone");
    }
    std::string statusLine() const override { return std::to_string(frames_) + " frames"; }

private:
    int frames_ = 0;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"engine_fixture", "1.0.0", "A tracker that loses its cable and a sink that throws"};
    d.factories.tracker = trident::makeFactory<trident::TrackerDevice, CutCableTracker>();
    d.factories.tracking_sink = trident::makeFactory<trident::TrackingSink, ThrowingSink>();
    return d;
}

}  // namespace
TRIDENT_PLUGIN(describe)
