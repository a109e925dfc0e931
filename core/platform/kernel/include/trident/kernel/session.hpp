#pragma once
// A running site: its configuration, the plugins it loaded and the event bus. Shared by the
// command-line shell and the clinical app.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "trident/frame_io/recording_source.hpp"
#include "trident/kernel/events.hpp"
#include "trident/kernel/plugin_registry.hpp"
#include "trident/kernel/roles.hpp"
#include "trident/kernel/site_config.hpp"

namespace trident::kernel {

struct TrackerOpenResult {
    std::shared_ptr<TrackerDevice> tracker;  // null on failure
    std::string error;
    bool bad_config = false;  // the failure was a configuration error (exit code 2)
};

struct SinkOpenResult {
    std::string plugin;
    std::shared_ptr<TrackingSink> sink;  // null on failure
    std::string error;
    bool bad_config = false;
};

class Session {
public:
    // Scans the bundled plugin folder and the site's folders with the site's policy.
    explicit Session(SiteConfig site);

    const SiteConfig& site() const { return site_; }
    PluginRegistry& plugins() { return registry_; }
    // The patient side's plugins (volume source, registration, planner, reporter, instrument model,
    // post-operative evaluation), as the site chooses them.
    const PatientRoles& roles() const { return roles_; }
    EventBus& events() { return bus_; }
    // Publishes what the scan loaded and refused, and site entries that matched nothing (call after
    // subscribing).
    void announcePlugins();

    // Creates and configures the site's tracker. A plugin that throws while it is created or
    // configured is reported on the bus and skipped: the result carries the reason.
    TrackerOpenResult openTracker();
    // Creates, configures and starts each of the site's tracking sinks, in site order; a sink that
    // fails is reported on the bus and returned with its reason, the others still open.
    std::vector<SinkOpenResult> openSinks();
    // What the frame source recorder has written, when the site's frame_source has "record".
    std::optional<frame_io::RecordingStats> recordingStats() const;

private:
    SiteConfig site_;
    PluginRegistry registry_;
    PatientRoles roles_{site_, registry_};
    EventBus bus_;
    std::shared_ptr<frame_io::RecordingFrameSource> recorder_;
};

}  // namespace trident::kernel
