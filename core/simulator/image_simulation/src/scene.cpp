#include "trident/image_simulation/scene.hpp"

#include "trident/config/tool_file.hpp"

namespace trident::image_simulation {
namespace {

using simulation::makePivot;
using simulation::makeStatic;
using simulation::Motion;
using simulation::parsePoseSimulatorSettings;
using simulation::rotationFromEulerDeg;

std::shared_ptr<const Motion> staticAt(const Eigen::Vector3d& p, const Eigen::Vector3d& euler_deg) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = rotationFromEulerDeg(euler_deg);
    pose.translation() = p;
    return makeStatic(pose);
}

}  // namespace

ToolDefinition defaultHandpiece() {
    ToolDefinition t;
    t.name = "handpiece";
    t.markers = {{-40.0, 0.0, 0.0}, {35.0, 0.0, 0.0}, {0.0, 55.0, 0.0}};
    t.tip = Eigen::Vector3d(0.0, -25.0, -140.0);
    t.axis = Eigen::Vector3d(0.0, 0.17, -0.985).normalized();
    t.max_fre_mm = 0.3;
    return t;
}

ToolDefinition defaultReference() {
    ToolDefinition t;
    t.name = "reference";
    t.markers = {{0.0, 0.0, 0.0}, {52.0, 0.0, 0.0}, {0.0, 71.0, 0.0}, {41.0, 58.0, 12.0}};
    t.max_fre_mm = 0.3;
    return t;
}

std::vector<PlacedTool> Scene::placed(std::uint64_t index) const {
    std::vector<PlacedTool> out;
    const double t = static_cast<double>(index) / image.rate_hz;
    for (const auto& tool : tools) {
        for (const auto& s : motion.scripts) {
            if (s.tool == tool.name) out.push_back({tool, s.motion->poseAt(t)});
        }
    }
    return out;
}

Scene defaultScene(int spurious, std::uint64_t seed) {
    Scene s;
    s.rig = camera::makeSimulatedRig(s.rig_spec);
    s.tools = {defaultHandpiece(), defaultReference()};
    // The markers face the cameras: the tool's z axis points back at the rig.
    s.motion.scripts.push_back({"handpiece", makePivot({0.0, 20.0, 900.0}, *s.tools[0].tip, {0.0, 0.3, -1.0}, 30.0, 4.0)});
    s.motion.scripts.push_back({"reference", staticAt({40.0, 80.0, 880.0}, {180.0, 0.0, 0.0})});
    s.image.spurious.count = spurious;
    s.image.seed = seed;
    s.motion.seed = seed;
    return s;
}

Scene readScene(const config::JsonReader& root, const std::filesystem::path& base_dir) {
    root.expectObject({"rig", "tools", "motions", "rate_hz", "seed", "led", "sensor", "spurious", "faults"});
    Scene s = defaultScene();
    if (auto rig = root.optionalChild("rig")) {
        rig->expectObject({"baseline_mm", "verge_distance_mm", "triangular", "middle_rise_mm", "distortion"});
        s.rig_spec.baseline_mm = rig->optionalNumber("baseline_mm", s.rig_spec.baseline_mm, 10.0, 2000.0);
        s.rig_spec.verge_distance_mm = rig->optionalNumber("verge_distance_mm", s.rig_spec.verge_distance_mm, 100, 5000);
        s.rig_spec.triangular = rig->optionalBool("triangular", s.rig_spec.triangular);
        s.rig_spec.middle_rise_mm = rig->optionalNumber("middle_rise_mm", s.rig_spec.middle_rise_mm, 1.0, 1000.0);
        if (rig->has("distortion")) {
            const auto d = rig->requiredNumbers("distortion", 5);
            std::copy(d.begin(), d.end(), s.rig_spec.dist.begin());
        }
    }
    s.rig = camera::makeSimulatedRig(s.rig_spec);
    s.image.rate_hz = root.optionalNumber("rate_hz", s.image.rate_hz, 0.1, 10000.0);
    s.image.seed = static_cast<std::uint64_t>(root.optionalInteger("seed", 1, 0, INT64_MAX));
    if (root.has("tools")) {
        s.tools.clear();
        for (const auto& t : root.array("tools")) {
            s.tools.push_back(t.node().is_string() ? config::loadToolFile(base_dir / t.asString())
                                                   : config::readToolDefinition(t));
        }
    }
    if (root.has("motions") || root.has("tools")) {
        // The motions in the simulated_tracker's format, read by its parser.
        config::Json params = {{"realtime", false}, {"rate_hz", s.image.rate_hz}};
        params["motions"] = root.has("motions") ? root.node().at("motions") : config::Json::array();
        PluginConfig pc{params.dump(), root.source(), root.pointer(), base_dir, s.tools};
        s.motion = parsePoseSimulatorSettings(pc, s.tools);
    }
    if (auto led = root.optionalChild("led")) {
        led->expectObject({"diameter_mm", "peak_dn", "blur_sigma_px"});
        s.image.led.diameter_mm = led->optionalNumber("diameter_mm", s.image.led.diameter_mm, 0.1, 50.0);
        s.image.led.peak_dn = led->optionalNumber("peak_dn", s.image.led.peak_dn, 1.0, 1000.0);
        s.image.led.blur_sigma_px = led->optionalNumber("blur_sigma_px", s.image.led.blur_sigma_px, 0.0, 20.0);
    }
    if (auto sensor = root.optionalChild("sensor")) {
        sensor->expectObject({"background_dn", "read_noise_dn", "sixteen_bit"});
        s.image.sensor.background_dn = sensor->optionalNumber("background_dn", s.image.sensor.background_dn, 0, 255);
        s.image.sensor.read_noise_dn = sensor->optionalNumber("read_noise_dn", s.image.sensor.read_noise_dn, 0, 100);
        s.image.sensor.sixteen_bit = sensor->optionalBool("sixteen_bit", false);
    }
    if (auto sp = root.optionalChild("spurious")) {
        sp->expectObject({"count"});
        s.image.spurious.count = static_cast<int>(sp->optionalInteger("count", s.image.spurious.count, 0, 10000));
    }
    if (auto f = root.optionalChild("faults")) {
        f->expectObject({"blocked_cameras", "missing_cameras", "hidden_markers", "masks", "trigger_offset",
                         "timestamp_offset_ms"});
        for (const auto& c : f->array("blocked_cameras", false)) s.faults.blocked_cameras.insert(c.asString());
        for (const auto& c : f->array("missing_cameras", false)) s.faults.missing_cameras.insert(c.asString());
        for (const auto& h : f->array("hidden_markers", false)) {
            h.expectObject({"tool", "marker"});
            s.faults.hidden_markers.insert(
                {h.requiredString("tool"), static_cast<int>(h.optionalInteger("marker", 0, 0, 1000))});
        }
        for (const auto& m : f->array("masks", false)) {
            m.expectObject({"camera", "x", "y", "width", "height", "level_dn"});
            Mask mask;
            mask.x = static_cast<int>(m.optionalInteger("x", 0, 0, 100000));
            mask.y = static_cast<int>(m.optionalInteger("y", 0, 0, 100000));
            mask.width = static_cast<int>(m.optionalInteger("width", 100, 1, 100000));
            mask.height = static_cast<int>(m.optionalInteger("height", 100, 1, 100000));
            mask.level_dn = m.optionalNumber("level_dn", mask.level_dn, 0.0, 255.0);
            s.faults.masks[m.requiredString("camera")].push_back(mask);
        }
        if (auto t = f->optionalChild("trigger_offset")) {
            for (const auto& [cam, v] : t->node().items()) {
                s.faults.trigger_offset[cam] = t->optionalInteger(cam, 0, -1000000, 1000000);
            }
        }
        if (auto t = f->optionalChild("timestamp_offset_ms")) {
            for (const auto& [cam, v] : t->node().items()) {
                s.faults.timestamp_offset_ms[cam] = t->requiredNumber(cam, -1e6, 1e6);
            }
        }
    }
    return s;
}

Scene loadScene(const std::filesystem::path& file) {
    const config::Json j = config::readJsonFile(file);
    return readScene(config::JsonReader(j, file.string()), std::filesystem::absolute(file).parent_path());
}

}  // namespace trident::image_simulation
