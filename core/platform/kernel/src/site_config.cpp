#include "trident/kernel/site_config.hpp"

#include <algorithm>
#include <cctype>

#include "trident/config/json_reader.hpp"
#include "trident/config/tool_file.hpp"

namespace trident::kernel {
namespace fs = std::filesystem;
using config::JsonReader;

namespace {

fs::path resolve(const fs::path& base, const std::string& p) {
    const fs::path path(p);
    return path.is_absolute() ? path : (base / path).lexically_normal();
}

bool isSha256Hex(const std::string& s) {
    return s.size() == 64 && std::all_of(s.begin(), s.end(), [](unsigned char c) {
               return std::isdigit(c) || (c >= 'a' && c <= 'f');
           });
}

void readPlugins(const JsonReader& node, const fs::path& base, SiteConfig& site) {
    node.expectObject({"dirs", "load", "pins", "pinned_only"});
    for (const auto& d : node.array("dirs", false)) site.plugin_dirs.push_back(resolve(base, d.asString()));
    for (const auto& n : node.array("load", false)) site.policy.only.push_back(n.asString());
    if (auto pins = node.optionalChild("pins")) {
        for (const auto& [name, value] : pins->node().items()) {
            if (!value.is_string() || !isSha256Hex(value.get<std::string>())) {
                pins->fail(name, "expected a SHA-256 digest (64 lower-case hex digits), got " +
                                     config::describe(value));
            }
            site.policy.pins[name] = value.get<std::string>();
        }
    }
    site.policy.pinned_only = node.optionalBool("pinned_only", false);
}

DeviceSpec readDevice(const JsonReader& node, const fs::path& base, bool recordable = false) {
    if (recordable) {
        node.expectObject({"plugin", "params", "record"});
    } else {
        node.expectObject({"plugin", "params"});
    }
    DeviceSpec spec;
    spec.plugin = node.requiredString("plugin");
    spec.pointer = node.pointer();
    spec.config.base_dir = base;
    spec.config.source = node.source();
    spec.config.pointer = node.pointer() + "/params";
    if (auto params = node.optionalChild("params")) spec.config.params_json = params->node().dump();
    return spec;
}

}  // namespace

SiteConfig loadSiteConfig(const fs::path& file) {
    const config::Json json = config::readJsonFile(file);
    const JsonReader root(json, file.string());
    root.expectObject({"site", "plugins", "tracker", "frame_source", "sinks", "tools", "calibration", "logging", "gui",
                       "safety", "registration", "volume_source", "planner", "reporter", "instrument_model",
                       "postop_evaluation"});
    SiteConfig site;
    site.file = file;
    const fs::path base = fs::absolute(file).parent_path();
    site.name = root.requiredString("site");
    if (auto plugins = root.optionalChild("plugins")) readPlugins(*plugins, base, site);
    if (auto tracker = root.optionalChild("tracker")) site.tracker = readDevice(*tracker, base);
    for (const auto& t : root.array("tools", false)) {
        if (t.node().is_string()) {
            try {
                site.tools.push_back(config::loadToolFile(resolve(base, t.asString())));
            } catch (const ConfigError& e) {
                t.failHere(std::string("tool file: ") + e.what());
            }
        } else {
            site.tools.push_back(config::readToolDefinition(t));
        }
        for (std::size_t i = 0; i + 1 < site.tools.size(); ++i) {
            if (site.tools[i].name == site.tools.back().name)
                t.failHere("duplicate tool name '" + site.tools.back().name + "'");
        }
    }
    if (auto source = root.optionalChild("frame_source")) {
        site.frame_source = readDevice(*source, base, true);
        if (auto dir = source->optionalString("record")) {
            if (dir->empty()) source->fail("record", "expected a folder for the recorded frame triplets");
            site.frame_source->record_dir = resolve(base, *dir);
        }
    }
    for (auto* spec : {&site.tracker, &site.frame_source}) {
        if (*spec) (*spec)->config.tools = site.tools;
    }
    for (const auto& sink : root.array("sinks", false)) {
        site.sinks.push_back(readDevice(sink, base));
        site.sinks.back().config.tools = site.tools;
    }
    if (auto cal = root.optionalString("calibration")) {
        site.calibration = resolve(base, *cal);
        std::error_code ec;
        if (!fs::is_regular_file(*site.calibration, ec))
            root.fail("calibration", "file not found: " + site.calibration->string());
    }
    if (auto log = root.optionalChild("logging")) {
        log->expectObject({"dir", "level"});
        if (auto dir = log->optionalString("dir")) site.log.dir = resolve(base, *dir);
        if (auto level = log->optionalString("level")) {
            static const std::vector<std::string> kLevels = {"trace", "debug", "info", "warn", "error", "off"};
            if (std::find(kLevels.begin(), kLevels.end(), *level) == kLevels.end())
                log->fail("level", "expected one of trace, debug, info, warn, error, off; got \"" + *level + "\"");
            site.log.level = *level;
        }
    }
    if (auto gui = root.optionalChild("gui")) {
        gui->expectObject({"alarm_sound", "alarm_volume"});
        if (auto sound = gui->optionalString("alarm_sound")) {
            if (sound->empty()) gui->fail("alarm_sound", "expected a WAV file or \"tone\"");
            site.gui.alarm_sound = *sound == "tone" ? *sound : resolve(base, *sound).string();
        }
        site.gui.alarm_volume = gui->optionalNumber("alarm_volume", 1.0, 0.0, 1.0);
    }
    if (auto safety = root.optionalChild("safety")) {
        safety->expectObject({"stale_after_ms"});
        site.safety.stale_after_ms = safety->optionalNumber("stale_after_ms", site.safety.stale_after_ms, 10.0, 1000.0);
    }
    if (auto reg = root.optionalChild("registration")) {
        reg->expectObject({"methods", "max_fre_mm", "max_fiducial_error_mm", "max_verification_error_mm"});
        for (const auto& method : reg->array("methods", false)) {
            site.roles.registration.push_back(readDevice(method, base));
            for (std::size_t i = 0; i + 1 < site.roles.registration.size(); ++i) {
                if (site.roles.registration[i].plugin == site.roles.registration.back().plugin)
                    method.fail("plugin", "plugin '" + site.roles.registration.back().plugin + "' is offered twice");
            }
        }
        if (reg->has("methods") && site.roles.registration.empty())
            reg->fail("methods", "expected at least one registration method ({\"plugin\": NAME, \"params\": {...}})");
        const auto limit = [&](const char* key) -> std::optional<double> {
            if (!reg->has(key)) return std::nullopt;
            return reg->optionalNumber(key, 0.0, 0.01, 10.0);
        };
        site.registration.max_fre_mm = limit("max_fre_mm");
        site.registration.max_fiducial_error_mm = limit("max_fiducial_error_mm");
        site.registration.max_verification_error_mm = limit("max_verification_error_mm");
    }
    const std::pair<const char*, std::optional<DeviceSpec>*> roles[] = {
        {"volume_source", &site.roles.volume_source}, {"planner", &site.roles.planner},
        {"reporter", &site.roles.reporter},           {"instrument_model", &site.roles.instrument_model},
        {"postop_evaluation", &site.roles.postop_evaluation}};
    for (const auto& [key, spec] : roles) {
        if (auto node = root.optionalChild(key)) *spec = readDevice(*node, base);
    }
    return site;
}

SiteConfig defaultSite() {
    SiteConfig site;
    site.name = "default";
    return site;
}

}  // namespace trident::kernel
