// simulated_tracker: the pose-level simulator (core/simulator/simulation) as a tracker device, and the
// image-level simulator (core/simulator/image_simulation) as a multi-camera frame source.
#include <thread>

#include "trident/config/tool_file.hpp"
#include "trident/image_simulation/scene.hpp"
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
        const auto due = trident::dueTime(start_, next_, s.rate_hz);
        if (s.realtime && !trident::waitUntilDue(due, timeout)) return std::nullopt;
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

// Renders the scene's frame triplets, paced at its rate in wall time (or as fast as asked).
class SimulatedFrameSource final : public trident::FrameSource {
public:
    void configure(const trident::PluginConfig& config) override {
        auto json = trident::config::parseJson(config.params_json, config.where());
        const trident::config::JsonReader root(json, config.source, config.pointer);
        root.expectObject({"scene", "realtime", "frames"});
        realtime_ = root.optionalBool("realtime", true);
        frames_ = static_cast<std::uint64_t>(root.optionalInteger("frames", 0, 0, INT64_MAX));
        trident::config::Json scene = root.has("scene") ? root.node().at("scene") : trident::config::Json::object();
        if (!scene.is_object()) root.fail("scene", "expected a scene object");
        if (!scene.contains("tools") && !config.tools.empty()) {
            // Render the site's tools; without motions they stand still 900 mm in front of the rig.
            scene["tools"] = trident::config::Json::array();
            for (const auto& t : config.tools) scene["tools"].push_back(trident::config::toJson(t));
            if (!scene.contains("motions")) {
                scene["motions"] = trident::config::Json::array();
                double x = -80.0;
                for (const auto& t : config.tools) {
                    scene["motions"].push_back({{"tool", t.name}, {"type", "static"}, {"position", {x, 0.0, 900.0}},
                                                {"rotation_deg", {180.0, 0.0, 0.0}}});
                    x += 120.0;
                }
            }
        }
        const trident::config::JsonReader scene_reader(scene, config.source, config.pointer + "/scene");
        scene_.emplace(trident::image_simulation::readScene(scene_reader, config.base_dir));
        simulator_.emplace(scene_->rig, scene_->image);
    }

    std::vector<std::string> cameraNames() const override {
        std::vector<std::string> names;
        for (const auto& c : scene_->rig.cameras) names.push_back(c.name());
        return names;
    }

    void start() override {
        if (!simulator_) throw trident::DeviceError("simulated frame source: start() before configure()");
        start_ = trident::SteadyClock::now();
        next_ = 0;
    }
    void stop() override {}

    std::optional<trident::FrameSet> grab(std::chrono::milliseconds timeout) override {
        if (frames_ > 0 && next_ >= frames_) {
            std::this_thread::sleep_for(timeout);
            return std::nullopt;
        }
        const auto due = trident::dueTime(start_, next_, scene_->image.rate_hz);
        if (realtime_ && !trident::waitUntilDue(due, timeout)) return std::nullopt;
        auto rendered = simulator_->render(scene_->placed(next_), next_, scene_->faults);
        // Timestamps on the wall clock of this run, keeping any simulated skew between cameras.
        const auto base = realtime_ ? due : trident::SteadyClock::now();
        const auto offset = base - trident::dueTime({}, next_, scene_->image.rate_hz);
        for (auto& [name, f] : rendered.frames.cameras) f.timestamp.time += offset;
        ++next_;
        return std::move(rendered.frames);
    }

private:
    std::optional<trident::image_simulation::Scene> scene_;
    std::optional<trident::image_simulation::ImageSimulator> simulator_;
    bool realtime_ = true;
    std::uint64_t frames_ = 0;
    std::uint64_t next_ = 0;
    trident::SteadyClock::time_point start_{};
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"simulated_tracker", "0.1.0",
                  "Simulator: scripted tool motion as tool poses (tracker) or rendered NIR frame triplets (frame source), seeded"};
    d.factories.tracker = trident::makeFactory<trident::TrackerDevice, SimulatedTracker>();
    d.factories.frame_source = trident::makeFactory<trident::FrameSource, SimulatedFrameSource>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
