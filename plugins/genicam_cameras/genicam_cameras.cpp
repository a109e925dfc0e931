// genicam_cameras: GenICam cameras (USB3 Vision, GigE Vision) through Aravis (core/platform/genicam) as a
// multi-camera frame source with hardware-triggered triplets and automatic reconnection.
#include <fstream>
#include <optional>

#include "trident/config/json_reader.hpp"
#include "trident/genicam/camera_rig.hpp"
#include "trident/sdk/sdk.hpp"

namespace {

class GenicamCameras final : public trident::FrameSource {
public:
    void configure(const trident::PluginConfig& config) override {
        const auto json = trident::config::parseJson(config.params_json, config.where());
        const trident::config::JsonReader root(json, config.source, config.pointer);
        auto settings = trident::genicam::readRigSettings(root, {"statistics_file"});
        if (const auto file = root.optionalString("statistics_file")) {
            if (file->empty()) root.fail("statistics_file", "expected a file path, got an empty string");
            const std::filesystem::path p(*file);
            stats_file_ = p.is_absolute() ? p : config.base_dir / p;
            std::error_code ec;
            std::filesystem::create_directories(stats_file_.parent_path(), ec);
            if (!std::filesystem::is_directory(stats_file_.parent_path()))
                root.fail("statistics_file", "cannot create the folder " + stats_file_.parent_path().string() +
                                                 (ec ? ": " + ec.message() : std::string()));
        }
        rig_.emplace(std::move(settings));
    }

    std::vector<std::string> cameraNames() const override { return rig_ ? rig_->cameraNames() : std::vector<std::string>{}; }

    void start() override {
        if (!rig_) throw std::runtime_error("genicam_cameras: start() before configure()");
        rig_->start();
        last_stats_ = trident::SteadyClock::now();
    }

    void stop() override {
        if (!rig_) return;
        rig_->stop();
        writeStatistics();
    }

    std::optional<trident::FrameSet> grab(std::chrono::milliseconds timeout) override {
        auto set = rig_->grab(timeout);
        if (!stats_file_.empty() && trident::SteadyClock::now() - last_stats_ >= std::chrono::seconds(1)) {
            last_stats_ = trident::SteadyClock::now();
            writeStatistics();
        }
        return set;
    }

    std::vector<trident::CameraStatistics> statistics() const override {
        std::vector<trident::CameraStatistics> out;
        if (!rig_) return out;
        for (const auto& c : rig_->statistics().cameras) {
            out.push_back({c.name, c.state, c.frames_received, c.frames_delivered, c.frames_dropped, c.frames_missed,
                           c.reconnects, c.latency_ms_mean, c.latency_ms_max, c.skew_ms_mean, c.skew_ms_max});
        }
        return out;
    }

    // The rig's statistics as one JSON object (trident/genicam/statistics.hpp, toJson).
    std::string statisticsJson() const { return rig_ ? trident::genicam::toJson(rig_->statistics()) : "{}"; }

private:
    // Rewritten whole (write, then rename) so that a reader never sees half a file.
    void writeStatistics() const {
        if (stats_file_.empty() || !rig_) return;
        const auto tmp = stats_file_.string() + ".tmp";
        {
            std::ofstream out(tmp, std::ios::trunc);
            if (!out) return;
            out << statisticsJson() << '\n';
        }
        std::error_code ec;
        std::filesystem::rename(tmp, stats_file_, ec);
    }

    std::optional<trident::genicam::CameraRig> rig_;
    std::filesystem::path stats_file_;
    trident::SteadyClock::time_point last_stats_{};
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"genicam_cameras", "0.1.0",
                  "GenICam cameras (USB3 Vision, GigE Vision) through Aravis: hardware-triggered triplets, reconnection"};
    d.factories.frame_source = trident::makeFactory<trident::FrameSource, GenicamCameras>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
