// frame_folder: recorded frame triplets (BRIEF section 4 layout, core/platform/frame_io) as a frame source.
#include <thread>

#include "trident/config/json_reader.hpp"
#include "trident/frame_io/frame_folder.hpp"
#include "trident/sdk/sdk.hpp"

namespace {

class FrameFolderSource final : public trident::FrameSource {
public:
    void configure(const trident::PluginConfig& config) override {
        const auto json = trident::config::parseJson(config.params_json, config.where());
        const trident::config::JsonReader root(json, config.source, config.pointer);
        root.expectObject({"folder", "cameras", "rate_hz", "loop"});
        const std::filesystem::path folder = root.requiredString("folder");
        folder_ = folder.is_absolute() ? folder : config.base_dir / folder;
        cameras_ = {"left", "middle", "right"};
        if (root.has("cameras")) {
            cameras_.clear();
            for (const auto& c : root.array("cameras")) cameras_.push_back(c.asString());
        }
        rate_hz_ = root.optionalNumber("rate_hz", 0.0, 0.0, 10000.0);
        loop_ = root.optionalBool("loop", false);
        try {
            indices_ = trident::frame_io::listFrameIndices(folder_);
            timing_ = trident::frame_io::loadTiming(folder_);
        } catch (const trident::ConfigError& e) {
            root.fail("folder", e.what());
        }
        if (indices_.empty()) root.fail("folder", folder_.string() + ": no NNNNNN_<camera>.png frames");
    }

    std::vector<std::string> cameraNames() const override { return cameras_; }
    void start() override {
        next_ = 0;
        start_ = trident::SteadyClock::now();
    }
    void stop() override {}

    std::optional<trident::FrameSet> grab(std::chrono::milliseconds timeout) override {
        if (next_ >= indices_.size()) {
            if (!loop_) {
                std::this_thread::sleep_for(timeout);  // end of the recording
                return std::nullopt;
            }
            next_ = 0;
        }
        if (rate_hz_ > 0 && !trident::waitUntilDue(trident::dueTime(start_, played_, rate_hz_), timeout)) {
            return std::nullopt;
        }
        auto set = trident::frame_io::readTriplet(folder_, indices_[next_++], cameras_, {}, timing_);
        // Played now; with timing.csv each camera keeps its recorded offset from the triplet's first.
        const auto now = trident::SteadyClock::now();
        std::optional<trident::SteadyClock::time_point> first;
        for (const auto& [name, f] : set.cameras) {
            if (f.image && (!first || f.timestamp.time < *first)) first = f.timestamp.time;
        }
        for (auto& [name, f] : set.cameras) f.timestamp.time = first && f.image ? now + (f.timestamp.time - *first) : now;
        ++played_;
        return set;
    }

private:
    std::filesystem::path folder_;
    std::vector<std::string> cameras_;
    std::vector<std::uint64_t> indices_;
    std::optional<trident::frame_io::FrameTiming> timing_;
    double rate_hz_ = 0.0;
    bool loop_ = false;
    std::size_t next_ = 0;
    std::uint64_t played_ = 0;
    trident::SteadyClock::time_point start_{};
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"frame_folder", "0.1.0", "Recorded frame triplets (NNNNNN_<camera>.png) as a frame source"};
    d.factories.frame_source = trident::makeFactory<trident::FrameSource, FrameFolderSource>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
