#include "trident/kernel/session.hpp"

#include "trident/kernel/paths.hpp"

namespace trident::kernel {

namespace {

struct OpenFailure {
    std::string error;
    bool bad_config = false;
};

// Runs `open` and turns what a plugin can throw into one message naming the plugin and the step.
template <typename Open>
std::optional<OpenFailure> tryOpen(const std::string& kind, const std::string& plugin, const std::string& step,
                                   Open&& open) {
    const std::string who = kind + " plugin '" + plugin + "'";
    try {
        open();
        return std::nullopt;
    } catch (const ConfigError& e) {
        return OpenFailure{who + " rejected its configuration: " + e.what(), true};
    } catch (const PluginError& e) {
        return OpenFailure{e.what(), false};
    } catch (const std::exception& e) {
        return OpenFailure{who + " failed " + step + ": " + e.what(), false};
    } catch (...) {
        return OpenFailure{who + " threw a non-standard exception", false};
    }
}

}  // namespace

Session::Session(SiteConfig site) : site_(std::move(site)) {
    std::vector<std::filesystem::path> dirs{bundledPluginDir()};
    dirs.insert(dirs.end(), site_.plugin_dirs.begin(), site_.plugin_dirs.end());
    registry_.scan(dirs, site_.policy);
}

void Session::announcePlugins() {
    for (const auto& p : registry_.loaded()) {
        bus_.publish({"plugin", p.manifest.name, Severity::Info,
                      "loaded plugin " + p.manifest.name + " " + p.manifest.version + " from " + p.file.string(),
                      now()});
    }
    for (const auto& r : registry_.refused()) {
        bus_.publish({"plugin", r.file.stem().string(), Severity::Warning,
                      "refused plugin " + r.file.string() + ": " + r.reason, now()});
    }
    for (const auto& [name, digest] : site_.policy.pins) {
        if (!registry_.find(name)) {
            bus_.publish({"plugin", name, Severity::Warning,
                          "the site pins plugin '" + name + "' but no such plugin was loaded", now()});
        }
    }
    for (const auto& wanted : site_.policy.only) {
        if (!registry_.find(wanted)) {
            bus_.publish({"plugin", wanted, Severity::Warning,
                          "plugin '" + wanted + "' listed by the site was not loaded", now()});
        }
    }
}

TrackerOpenResult Session::openTracker() {
    TrackerOpenResult result;
    if (!site_.tracker) {
        result.error = site_.file.string() + ": /tracker: the site configures no tracker";
        result.bad_config = true;
        bus_.publish({"plugin", "tracker", Severity::Alarm, result.error, now()});
        return result;
    }
    const auto& spec = *site_.tracker;
    const auto failure = tryOpen("tracker", spec.plugin, "while being configured", [&] {
        auto tracker = registry_.createTracker(spec.plugin);
        tracker->configure(spec.config, site_.tools);
        if (auto* image_tracker = tracker->imageTracker()) {
            if (!site_.frame_source) {
                throw ConfigError(site_.file.string() + ": /frame_source",
                                  "tracker plugin '" + spec.plugin + "' needs a frame source; the site configures none");
            }
            std::shared_ptr<FrameSource> source = registry_.createFrameSource(site_.frame_source->plugin);
            source->configure(site_.frame_source->config);
            if (site_.frame_source->record_dir) {
                try {
                    recorder_ = std::make_shared<frame_io::RecordingFrameSource>(source, *site_.frame_source->record_dir);
                } catch (const ConfigError& e) {
                    throw ConfigError(site_.file.string() + ": /frame_source/record", e.what());
                }
                source = recorder_;
                bus_.publish({"plugin", site_.frame_source->plugin, Severity::Info,
                              "recording frame triplets to " + site_.frame_source->record_dir->string(), now()});
            }
            image_tracker->attachFrameSource(std::move(source));
        }
        result.tracker = std::move(tracker);
    });
    if (failure) {
        result.error = failure->error;
        result.bad_config = failure->bad_config;
    }
    if (!result.tracker) bus_.publish({"plugin", spec.plugin, Severity::Alarm, result.error, now()});
    return result;
}

std::vector<SinkOpenResult> Session::openSinks() {
    std::vector<SinkOpenResult> results;
    for (const auto& spec : site_.sinks) {
        SinkOpenResult r{spec.plugin, nullptr, {}, false};
        if (const auto failure = tryOpen("sink", spec.plugin, "to start", [&] {
                auto sink = registry_.createTrackingSink(spec.plugin);
                sink->configure(spec.config, site_.tools);
                sink->start();
                r.sink = std::move(sink);
            })) {
            r.error = failure->error;
            r.bad_config = failure->bad_config;
        }
        if (r.sink) {
            bus_.publish({"plugin", spec.plugin, Severity::Info, "sink '" + spec.plugin + "' started", now()});
        } else {
            bus_.publish({"plugin", spec.plugin, Severity::Alarm, r.error, now()});
        }
        results.push_back(std::move(r));
    }
    return results;
}

std::optional<frame_io::RecordingStats> Session::recordingStats() const {
    if (!recorder_) return std::nullopt;
    return recorder_->stats();
}

}  // namespace trident::kernel
