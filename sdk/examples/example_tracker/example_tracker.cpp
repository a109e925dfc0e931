// example_tracker: every configured tool circles about a centre at a steady rate.
// A template for third-party tracker plugins: a device class, a descriptor, TRIDENT_PLUGIN.
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <thread>
#include <trident/sdk/sdk.hpp>

namespace {

class ExampleTracker final : public trident::TrackerDevice {
public:
    void configure(const trident::PluginConfig& config, const std::vector<trident::ToolDefinition>& tools) override {
        nlohmann::json params;
        try {
            params = nlohmann::json::parse(config.params_json);
        } catch (const nlohmann::json::exception& e) {
            throw trident::ConfigError(config.where(), std::string("invalid JSON: ") + e.what());
        }
        for (const auto& [key, value] : params.items()) {
            if (key != "rate_hz" && key != "radius_mm" && key != "center")
                throw trident::ConfigError(config.where(key), "unknown key; expected rate_hz, radius_mm, center");
        }
        rate_hz_ = params.value("rate_hz", 30.0);
        if (!(rate_hz_ > 0.0 && rate_hz_ <= 1000.0))
            throw trident::ConfigError(config.where("rate_hz"), "expected a number in (0, 1000]");
        radius_ = params.value("radius_mm", 50.0);
        if (params.contains("center")) {
            const auto c = params["center"].get<std::vector<double>>();
            if (c.size() != 3) throw trident::ConfigError(config.where("center"), "expected [x, y, z]");
            center_ = {c[0], c[1], c[2]};
        }
        for (const auto& t : tools) names_.push_back(t.name);
    }

    void start() override {
        start_ = trident::SteadyClock::now();
        index_ = 0;
    }

    void stop() override {}

    std::optional<trident::TrackingFrame> nextFrame(std::chrono::milliseconds timeout) override {
        const auto period = std::chrono::duration<double>(1.0 / rate_hz_);
        const auto due = start_ + std::chrono::duration_cast<trident::SteadyClock::duration>(period * index_);
        if (due > trident::SteadyClock::now() + timeout) return std::nullopt;
        std::this_thread::sleep_until(due);
        trident::TrackingFrame frame;
        frame.timestamp = {due, index_};
        const double t = static_cast<double>(index_) / rate_hz_;
        for (std::size_t i = 0; i < names_.size(); ++i) {
            const double a = 2.0 * std::numbers::pi * (0.25 * t + static_cast<double>(i) / names_.size());
            Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
            pose.translation() = center_ + radius_ * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
            trident::ToolPose tool;
            tool.name = names_[i];
            tool.status = trident::ToolStatus::OK;
            tool.pose = trident::RigidTransform(names_[i], trident::frames::kTracker, pose);
            frame.tools.push_back(tool);
        }
        ++index_;
        return frame;
    }

    double nominalRateHz() const override { return rate_hz_; }

private:
    double rate_hz_ = 30.0;
    double radius_ = 50.0;
    Eigen::Vector3d center_{0.0, 0.0, 900.0};
    std::vector<std::string> names_;
    trident::SteadyClock::time_point start_{};
    std::uint64_t index_ = 0;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"example_tracker", "1.0.0", "Example third-party tracker: tools circling at a steady rate"};
    d.factories.tracker = trident::makeFactory<trident::TrackerDevice, ExampleTracker>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
