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
        if (!params.is_object()) throw trident::ConfigError(config.where(), "expected an object");
        for (const auto& [key, value] : params.items()) {
            if (key != "rate_hz" && key != "radius_mm" && key != "center")
                throw trident::ConfigError(config.where(key), "unknown key; expected rate_hz, radius_mm, center");
        }
        rate_hz_ = number(params, config, "rate_hz", 30.0, 1e-3, 1000.0);
        radius_ = number(params, config, "radius_mm", 50.0, 0.0, 1000.0);
        if (params.contains("center")) {
            const auto& c = params["center"];
            if (!c.is_array() || c.size() != 3 || !c[0].is_number() || !c[1].is_number() || !c[2].is_number())
                throw trident::ConfigError(config.where("center"), "expected [x, y, z] in mm");
            center_ = {c[0].get<double>(), c[1].get<double>(), c[2].get<double>()};
        }
        for (const auto& t : tools) names_.push_back(t.name);
    }

    void start() override {
        start_ = trident::SteadyClock::now();
        index_ = 0;
    }

    void stop() override {}

    std::optional<trident::TrackingFrame> nextFrame(std::chrono::milliseconds timeout) override {
        const auto due = trident::dueTime(start_, index_, rate_hz_);
        if (!trident::waitUntilDue(due, timeout)) return std::nullopt;  // nothing due within the timeout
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
    // A number field within [min, max]; errors name the field.
    static double number(const nlohmann::json& params, const trident::PluginConfig& config, const char* key,
                         double fallback, double min, double max) {
        if (!params.contains(key)) return fallback;
        const auto& v = params[key];
        if (!v.is_number() || v.get<double>() < min || v.get<double>() > max)
            throw trident::ConfigError(config.where(key), "expected a number in [" + std::to_string(min) + ", " +
                                                              std::to_string(max) + "], got " + v.dump());
        return v.get<double>();
    }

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
