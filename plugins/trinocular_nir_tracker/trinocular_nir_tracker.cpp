// trinocular_nir_tracker: the trinocular tracking pipeline (core/optical/tracking) as a tracker device over
// any frame source (simulated images, a recorded folder, real cameras).
#include <atomic>

#include "trident/camera/calibration_file.hpp"
#include "trident/sdk/sdk.hpp"
#include "trident/tracking/settings_json.hpp"

namespace {

class TrinocularNirTracker final : public trident::TrackerDevice, public trident::ImageTracker {
public:
    void configure(const trident::PluginConfig& config, const std::vector<trident::ToolDefinition>& tools) override {
        const auto json = trident::config::parseJson(config.params_json, config.where());
        const trident::config::JsonReader root(json, config.source, config.pointer);
        auto settings = trident::tracking::readPipelineSettings(root, {"calibration", "rate_hz"});
        const std::string file = root.requiredString("calibration");
        const std::filesystem::path path = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : config.base_dir / file;
        rate_hz_ = root.optionalNumber("rate_hz", 30.0, 0.1, 10000.0);
        trident::camera::CameraRig rig;
        try {
            rig = trident::camera::loadCalibration(path);
        } catch (const trident::ConfigError& e) {
            root.fail("calibration", e.what());
        }
        try {
            pipeline_.emplace(std::move(rig), tools, settings);
        } catch (const trident::ConfigError& e) {
            throw trident::ConfigError(config.source + ": /tools", e.what());
        }
    }

    trident::ImageTracker* imageTracker() override { return this; }
    void attachFrameSource(std::shared_ptr<trident::FrameSource> source) override { source_ = std::move(source); }
    std::vector<trident::CameraStatistics> cameraStatistics() const override {
        return source_ ? source_->statistics() : std::vector<trident::CameraStatistics>{};
    }

    void start() override {
        if (!pipeline_) throw trident::DeviceError("trinocular_nir_tracker: start() before configure()");
        if (!source_) throw trident::DeviceError("trinocular_nir_tracker: no frame source attached");
        pipeline_->reset();
        source_->start();
    }

    void stop() override {
        if (source_) source_->stop();
    }

    std::optional<trident::TrackingFrame> nextFrame(std::chrono::milliseconds timeout) override {
        auto frames = source_->grab(timeout);
        if (!frames) return std::nullopt;
        auto result = pipeline_->process(*frames);
        return std::move(result.frame);
    }

    double nominalRateHz() const override { return rate_hz_; }

private:
    std::optional<trident::tracking::TrinocularPipeline> pipeline_;
    std::shared_ptr<trident::FrameSource> source_;
    double rate_hz_ = 30.0;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"trinocular_nir_tracker", "0.1.0",
                  "Trinocular NIR tracker: LED detection, trinocular epipolar matching, tool poses"};
    d.factories.tracker = trident::makeFactory<trident::TrackerDevice, TrinocularNirTracker>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
