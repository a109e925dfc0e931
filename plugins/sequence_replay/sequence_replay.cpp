// sequence_replay: plays a PLUS sequence file (core/platform/igt) as a tracker, with the recorded timing (or
// faster, slower, as fast as possible), optionally in a loop.
#include <algorithm>
#include <thread>

#include "trident/config/json_reader.hpp"
#include "trident/igt/sequence_file.hpp"
#include "trident/igt/tracking_sequence.hpp"
#include "trident/sdk/sdk.hpp"

namespace {

class SequenceReplay final : public trident::TrackerDevice {
public:
    void configure(const trident::PluginConfig& config, const std::vector<trident::ToolDefinition>& tools) override {
        const auto json = trident::config::parseJson(config.params_json, config.where());
        const trident::config::JsonReader root(json, config.source, config.pointer);
        root.expectObject({"file", "timing", "speed", "loop", "tracker_name", "tools"});
        const std::filesystem::path file = root.requiredString("file");
        const auto path = file.is_absolute() ? file : config.base_dir / file;
        const std::string timing = root.optionalString("timing").value_or("original");
        if (timing != "original" && timing != "fast") {
            root.fail("timing", "expected \"original\" (recorded timestamps) or \"fast\" (as fast as possible), got \"" +
                                    timing + "\"");
        }
        fast_ = timing == "fast";
        speed_ = root.optionalNumber("speed", 1.0, 0.01, 100.0);
        loop_ = root.optionalBool("loop", false);
        const std::string tracker = root.optionalString("tracker_name").value_or(trident::igt::kTrackerName);
        try {
            sequence_ = trident::igt::readSequence(path);
        } catch (const trident::ConfigError& e) {
            root.fail("file", e.what());
        }
        if (sequence_.frames.empty()) root.fail("file", path.string() + ": the sequence has no frames");
        for (std::size_t i = 1; i < sequence_.frames.size(); ++i) {
            if (sequence_.frames[i].timestamp_s < sequence_.frames[i - 1].timestamp_s) {
                root.fail("file", path.string() + ":" + std::to_string(sequence_.frames[i].line) + ": frame " +
                                      std::to_string(i) + "'s Timestamp goes back in time");
            }
        }
        const auto names = sequence_.transformNames();
        const auto list = [&names] {
            std::string s;
            for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
            return s.empty() ? std::string("none") : s;
        };
        const auto require = [&](const std::string& transform, const std::string& key) {
            if (std::find(names.begin(), names.end(), transform) == names.end()) {
                root.fail(key, path.string() + " has no transform " + transform + " (it has: " + list() + ")");
            }
        };
        tools_.clear();
        if (root.has("tools")) {
            const auto map = root.child("tools");
            for (const auto& [tool, value] : map.node().items()) {
                if (!value.is_string() || value.get<std::string>().empty()) {
                    map.fail(tool, "expected the name of a transform in the file, got " + trident::config::describe(value));
                }
                require(value.get<std::string>(), "tools/" + tool);
                tools_.push_back({tool, value.get<std::string>()});
            }
            for (const auto& t : tools) {
                if (!map.has(t.name)) root.fail("tools", "the site's tool '" + t.name + "' has no transform here");
            }
        } else if (!tools.empty()) {
            for (const auto& t : tools) {
                require(trident::igt::transformName(t.name, tracker), "file");
                tools_.push_back({t.name, trident::igt::transformName(t.name, tracker)});
            }
        } else {
            const std::string suffix = "To" + tracker;
            for (const auto& n : names) {
                if (n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0) {
                    tools_.push_back({n.substr(0, n.size() - suffix.size()), n});
                }
            }
            if (tools_.empty()) root.fail("file", path.string() + " has no <Tool>To" + tracker + " transform (it has: " + list() + ")");
        }
        const double span = sequence_.frames.back().timestamp_s - sequence_.frames.front().timestamp_s;
        rate_hz_ = span > 0 ? static_cast<double>(sequence_.frames.size() - 1) / span * (fast_ ? 1.0 : speed_) : 0.0;
    }

    void start() override {
        next_ = 0;
        played_ = 0;
        start_ = trident::SteadyClock::now();
        loop_offset_s_ = 0.0;
    }
    void stop() override {}

    std::optional<trident::TrackingFrame> nextFrame(std::chrono::milliseconds timeout) override {
        if (sequence_.frames.empty()) throw trident::DeviceError("sequence_replay: nextFrame() before configure()");
        if (next_ >= sequence_.frames.size()) {
            if (!loop_) {
                std::this_thread::sleep_for(timeout);  // end of the recording
                return std::nullopt;
            }
            // The next pass starts one mean frame interval after the last frame.
            const auto& f = sequence_.frames;
            const double span = f.back().timestamp_s - f.front().timestamp_s;
            loop_offset_s_ += span + (f.size() > 1 ? span / static_cast<double>(f.size() - 1) : 0.0);
            next_ = 0;
        }
        const auto& sf = sequence_.frames[next_];
        trident::SteadyClock::time_point when = trident::SteadyClock::now();
        if (!fast_) {
            const double t = (sf.timestamp_s - sequence_.frames.front().timestamp_s + loop_offset_s_) / speed_;
            const auto due = start_ + std::chrono::duration_cast<trident::SteadyClock::duration>(std::chrono::duration<double>(t));
            if (!trident::waitUntilDue(due, timeout)) return std::nullopt;
            when = due;
        }
        auto frame = trident::igt::toTrackingFrame(sf, tools_);
        frame.timestamp.time = when;
        frame.timestamp.frame_index = played_++;
        ++next_;
        return frame;
    }

    double nominalRateHz() const override { return rate_hz_; }

private:
    trident::igt::Sequence sequence_;
    std::vector<trident::igt::ReplayTool> tools_;
    bool fast_ = false, loop_ = false;
    double speed_ = 1.0, rate_hz_ = 0.0, loop_offset_s_ = 0.0;
    std::size_t next_ = 0;
    std::uint64_t played_ = 0;
    trident::SteadyClock::time_point start_{};
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"sequence_replay", "0.1.0", "Plays a PLUS sequence file (.mha) as a tracker: recorded timing or fast, loop"};
    d.factories.tracker = trident::makeFactory<trident::TrackerDevice, SequenceReplay>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
