#pragma once
// The site configuration: which plugins to load (and pin), the tracker and its parameters, tools,
// calibration and logging. Validated on load; every error names the file and the JSON path.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "trident/kernel/plugin_registry.hpp"
#include "trident/sdk/config.hpp"
#include "trident/sdk/tool.hpp"

namespace trident::kernel {

struct DeviceSpec {
    std::string plugin;
    std::string pointer;  // where the spec is in the site file ("/planner", "/registration/methods/1")
    PluginConfig config;  // params as JSON text, with where they came from
    // frame_source only ("record"): every frame set delivered is also written here (BRIEF section 4 layout).
    std::optional<std::filesystem::path> record_dir;
};

struct LogSettings {
    std::optional<std::filesystem::path> dir;  // default: $XDG_STATE_HOME/trident/logs
    std::string level = "info";
};

// The clinical app's settings ("gui" in the site file; docs/user-guide.md).
struct GuiSettings {
    // "alarm_sound": a WAV file (relative to the site file) or "tone" (a generated beep) played in a loop
    // while a navigation alarm is active; absent: silent alarms.
    std::optional<std::string> alarm_sound;
    double alarm_volume = 1.0;  // "alarm_volume": 0..1
};

// Safety limits shared by every front end ("safety" in the site file).
struct SafetySettings {
    // "stale_after_ms": a pose older than this when it is shown is STALE, never live (10..1000).
    double stale_after_ms = 100.0;
};

// Registration limits ("registration" in the site file); unset keys keep the registration library's
// defaults (docs/registration.md).
struct RegistrationSettings {
    std::optional<double> max_fre_mm;                 // "max_fre_mm": RMS FRE of the fiducials used
    std::optional<double> max_fiducial_error_mm;      // "max_fiducial_error_mm": FRE of any one
    std::optional<double> max_verification_error_mm;  // "max_verification_error_mm": a verification landmark
};

// The patient side's plugins, one role each ({"plugin": NAME, "params": {...}} in the site file); a role
// the site leaves out is served by the in-tree plugin (kernel/roles.hpp).
struct RoleSpecs {
    std::optional<DeviceSpec> volume_source;      // "volume_source"
    std::vector<DeviceSpec> registration;         // "registration": {"methods": [...]}; the first is the default
    std::optional<DeviceSpec> planner;            // "planner"
    std::optional<DeviceSpec> reporter;           // "reporter"
    std::optional<DeviceSpec> instrument_model;   // "instrument_model"
    std::optional<DeviceSpec> postop_evaluation;  // "postop_evaluation"
};

struct SiteConfig {
    std::filesystem::path file;
    std::string name;
    std::vector<std::filesystem::path> plugin_dirs;  // searched after the bundled folder
    LoadPolicy policy;
    std::optional<DeviceSpec> tracker;
    std::optional<DeviceSpec> frame_source;  // for trackers that need camera frames
    std::vector<DeviceSpec> sinks;           // consumers of the tracking stream (streaming, recording)
    std::vector<ToolDefinition> tools;
    std::optional<std::filesystem::path> calibration;
    LogSettings log;
    GuiSettings gui;
    SafetySettings safety;
    RegistrationSettings registration;
    RoleSpecs roles;
};

// The site a command uses when it is given none: bundled plugins, every role served by its default.
SiteConfig defaultSite();

SiteConfig loadSiteConfig(const std::filesystem::path& file);

}  // namespace trident::kernel
