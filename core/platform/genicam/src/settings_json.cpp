#include <algorithm>
#include <cctype>
#include <cmath>

#include "trident/genicam/settings.hpp"

namespace trident::genicam {

int RigSettings::bufferCount() const {
    if (buffers > 0) return buffers;
    return std::max(4, static_cast<int>(std::ceil(rate_hz * 0.25)));
}

double RigSettings::maxWaitMs() const {
    return max_wait_ms > 0.0 ? max_wait_ms : std::max(20.0, 1.5 * 1000.0 / rate_hz);
}

double RigSettings::stallTimeoutMs() const {
    return stall_timeout_ms > 0.0 ? stall_timeout_ms : std::max(1000.0, 10.0 * 1000.0 / rate_hz);
}

AssemblerSettings RigSettings::assemblerSettings() const {
    AssemblerSettings a;
    for (const auto& c : cameras) a.cameras.push_back(c.name);
    a.rate_hz = rate_hz;
    a.tolerance_ms = tolerance_ms;
    a.max_wait_ms = maxWaitMs();
    a.min_cameras = min_cameras;
    a.queue_capacity = queue_capacity;
    return a;
}

namespace {

bool validFeatureName(const std::string& s) {
    if (s.empty()) return false;
    return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

bool validFeatureValue(const std::string& s) {
    return !s.empty() && std::none_of(s.begin(), s.end(), [](char c) {
        return std::isspace(static_cast<unsigned char>(c)) || c == '=' || c == '"' || c == '\'';
    });
}

}  // namespace

RigSettings readRigSettings(const config::JsonReader& root, const std::vector<std::string>& extra_keys) {
    std::vector<std::string> keys = {"cameras",  "pixel_format", "exposure_us",   "gain_db",
                                     "rate_hz",  "trigger",      "buffers",       "timestamps",
                                     "tolerance_ms", "max_wait_ms", "min_cameras", "queue_capacity",
                                     "reconnect_interval_ms", "stall_timeout_ms", "packet_size", "features"};
    keys.insert(keys.end(), extra_keys.begin(), extra_keys.end());
    root.expectObject(keys);
    RigSettings s;

    const auto cams = root.array("cameras");
    if (cams.empty()) root.fail("cameras", "expected at least one camera, got an empty array");
    for (std::size_t i = 0; i < cams.size(); ++i) {
        const auto& c = cams[i];
        c.expectObject({"name", "serial", "device_id", "address", "exposure_us", "gain_db", "trigger_source"});
        CameraSettings cs;
        cs.name = c.requiredString("name");
        if (cs.name.empty()) c.fail("name", "expected a non-empty camera name");
        for (std::size_t j = 0; j < s.cameras.size(); ++j)
            if (s.cameras[j].name == cs.name)
                c.fail("name", "duplicate camera name '" + cs.name + "' (also /cameras/" + std::to_string(j) + ")");
        int given = 0;
        for (const auto& [key, sel] : {std::pair{"serial", Selector::SerialNumber}, std::pair{"device_id", Selector::DeviceId},
                                       std::pair{"address", Selector::Address}}) {
            if (!c.has(key)) continue;
            ++given;
            cs.selector = sel;
            cs.id = c.requiredString(key);
            if (cs.id.empty()) c.fail(key, "expected a non-empty string");
        }
        if (given != 1)
            c.failHere("expected exactly one of serial, device_id, address to find camera '" + cs.name + "', got " +
                       std::to_string(given));
        cs.exposure_us = c.maybeNumber("exposure_us", 1.0, 1e7);
        cs.gain_db = c.maybeNumber("gain_db", -20.0, 60.0);
        if (c.has("trigger_source")) {
            cs.trigger_source = c.requiredString("trigger_source");
            if (cs.trigger_source->empty()) c.fail("trigger_source", "expected a line name such as \"Line1\"");
        }
        s.cameras.push_back(std::move(cs));
    }
    for (std::size_t i = 0; i < s.cameras.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
            if (s.cameras[i].selector == s.cameras[j].selector && s.cameras[i].id == s.cameras[j].id)
                root.fail("cameras/" + std::to_string(i), "camera '" + s.cameras[i].name + "' has the same " +
                                                               "identifier as camera '" + s.cameras[j].name + "': " +
                                                               s.cameras[i].id);

    if (const auto pf = root.optionalString("pixel_format")) {
        const auto f = sensorFormatFromName(*pf);
        if (!f) root.fail("pixel_format", "expected one of Mono8, Mono10, Mono12, Mono12Packed, Mono12p, Mono16; got \"" + *pf + "\"");
        s.pixel_format = *f;
    }
    s.exposure_us = root.maybeNumber("exposure_us", 1.0, 1e7);
    s.gain_db = root.maybeNumber("gain_db", -20.0, 60.0);
    s.rate_hz = root.optionalNumber("rate_hz", 30.0, 0.1, 1000.0);

    if (const auto trig = root.optionalChild("trigger")) {
        trig->expectObject({"mode", "source", "activation"});
        const std::string mode = trig->optionalString("mode").value_or("hardware");
        if (mode == "hardware") {
            s.trigger = TriggerMode::Hardware;
        } else if (mode == "software") {
            s.trigger = TriggerMode::Software;
        } else if (mode == "free_run") {
            s.trigger = TriggerMode::FreeRun;
        } else {
            trig->fail("mode", "expected \"hardware\", \"software\" or \"free_run\", got \"" + mode + "\"");
        }
        s.trigger_source = trig->optionalString("source").value_or("Line1");
        if (s.trigger_source.empty()) trig->fail("source", "expected a line name such as \"Line1\"");
        s.trigger_activation = trig->optionalString("activation").value_or("RisingEdge");
        static const std::vector<std::string> edges = {"RisingEdge", "FallingEdge", "AnyEdge", "LevelHigh", "LevelLow"};
        if (std::find(edges.begin(), edges.end(), s.trigger_activation) == edges.end())
            trig->fail("activation", "expected one of RisingEdge, FallingEdge, AnyEdge, LevelHigh, LevelLow; got \"" +
                                         s.trigger_activation + "\"");
    }

    s.buffers = static_cast<int>(root.optionalInteger("buffers", 0, 0, 1024));
    if (const auto ts = root.optionalString("timestamps")) {
        if (*ts == "device") {
            s.timestamps = TimestampSource::Device;
        } else if (*ts == "shared") {
            s.timestamps = TimestampSource::Shared;
        } else if (*ts == "host") {
            s.timestamps = TimestampSource::Host;
        } else {
            root.fail("timestamps", "expected \"device\", \"shared\" or \"host\", got \"" + *ts + "\"");
        }
    }
    const double half_period_ms = 0.5 * 1000.0 / s.rate_hz;
    s.tolerance_ms = root.optionalNumber("tolerance_ms", std::min(2.0, 0.5 * half_period_ms), 0.01, half_period_ms * 0.999);
    s.max_wait_ms = root.optionalNumber("max_wait_ms", 0.0, 0.0, 10000.0);
    if (s.max_wait_ms > 0.0 && s.max_wait_ms < s.tolerance_ms)
        root.fail("max_wait_ms", "expected at least tolerance_ms (" + std::to_string(s.tolerance_ms) + "), got " +
                                     std::to_string(s.max_wait_ms));
    s.min_cameras = static_cast<int>(root.optionalInteger("min_cameras", std::min<std::int64_t>(2, static_cast<std::int64_t>(s.cameras.size())), 1,
                                                          static_cast<std::int64_t>(s.cameras.size())));
    s.queue_capacity = static_cast<std::size_t>(root.optionalInteger("queue_capacity", 4, 1, 256));
    s.reconnect_interval_ms = root.optionalNumber("reconnect_interval_ms", 1000.0, 10.0, 600000.0);
    s.stall_timeout_ms = root.optionalNumber("stall_timeout_ms", 0.0, 0.0, 600000.0);
    if (root.has("packet_size")) s.packet_size = static_cast<int>(root.optionalInteger("packet_size", 1500, 576, 16384));

    if (const auto f = root.optionalChild("features")) {
        std::string text;
        for (const auto& [name, value] : f->node().items()) {
            if (!validFeatureName(name)) f->fail(name, "expected a GenICam feature name (letters, digits, _)");
            std::string v;
            if (value.is_string()) {
                v = value.get<std::string>();
            } else if (value.is_boolean()) {
                v = value.get<bool>() ? "true" : "false";
            } else if (value.is_number_integer()) {
                v = std::to_string(value.get<std::int64_t>());
            } else if (value.is_number()) {
                v = std::to_string(value.get<double>());
            } else {
                f->fail(name, "expected a string, number or boolean, got " + config::describe(value));
            }
            if (!validFeatureValue(v)) f->fail(name, "expected a value without spaces, quotes or '=', got \"" + v + "\"");
            text += (text.empty() ? "" : " ") + name + "=" + v;
        }
        s.features = text;
    }
    if (const auto bad = s.assemblerSettings().validate(); !bad.empty()) root.failHere(bad);
    return s;
}

}  // namespace trident::genicam
