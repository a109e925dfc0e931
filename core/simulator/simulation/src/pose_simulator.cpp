#include "trident/simulation/pose_simulator.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include "trident/config/json_reader.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::simulation {
namespace {


Eigen::Matrix3d readOrientation(const config::JsonReader& m) {
    return rotationFromEulerDeg(m.optionalVector3("rotation_deg").value_or(Eigen::Vector3d::Zero()));
}

std::shared_ptr<const Motion> readMotion(const config::JsonReader& m, const ToolDefinition& tool,
                                         const std::shared_ptr<RemoteChannel>& remote) {
    const std::string type = m.requiredString("type");
    const Eigen::Vector3d tip = tool.tip.value_or(Eigen::Vector3d::Zero());
    if (type == "static") {
        m.expectObject({"tool", "type", "position", "rotation_deg"});
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.linear() = readOrientation(m);
        pose.translation() = m.requiredVector3("position");
        return makeStatic(pose);
    }
    if (type == "pivot") {
        m.expectObject({"tool", "type", "pivot", "up", "cone_deg", "period_s"});
        if (!tool.tip) m.fail("tool", "pivoting needs a tool with a tip; '" + tool.name + "' has none");
        Eigen::Vector3d up = m.optionalVector3("up").value_or(Eigen::Vector3d(0, 0, -1));
        if (up.norm() < 1e-9) m.fail("up", "expected a non-zero direction");
        return makePivot(m.requiredVector3("pivot"), tip, up, m.optionalNumber("cone_deg", 30.0, 0.0, 80.0),
                         m.optionalNumber("period_s", 4.0, 0.01, 3600.0));
    }
    if (type == "drill") {
        m.expectObject({"tool", "type", "entry", "direction", "depth_mm", "speed_mm_s", "rotation_deg"});
        const Eigen::Vector3d dir = m.requiredVector3("direction");
        if (dir.norm() < 1e-9) m.fail("direction", "expected a non-zero direction");
        return makeDrill(m.requiredVector3("entry"), dir, tip, readOrientation(m),
                         m.optionalNumber("depth_mm", 10.0, 0.1, 100.0),
                         m.optionalNumber("speed_mm_s", 2.0, 1e-3, 1000.0));
    }
    if (type == "remote") {
        m.expectObject({"tool", "type", "position", "rotation_deg"});
        if (!remote) m.fail("type", "a remote motion needs the simulator's \"remote\" channel");
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.linear() = readOrientation(m);
        pose.translation() = m.requiredVector3("position");
        return makeRemote(remote, tool.name, pose);
    }
    if (type == "random") {
        m.expectObject({"tool", "type", "center", "extent_mm", "angle_deg", "speed_hz", "seed", "rotation_deg"});
        return makeRandomSmooth(m.requiredVector3("center"),
                                m.optionalVector3("extent_mm").value_or(Eigen::Vector3d(100, 50, 100)),
                                readOrientation(m), m.optionalNumber("angle_deg", 20.0, 0.0, 90.0),
                                m.optionalNumber("speed_hz", 0.2, 1e-3, 100.0),
                                static_cast<std::uint64_t>(m.optionalInteger("seed", 7, 0, INT64_MAX)));
    }
    m.fail("type", "expected one of static, pivot, drill, random, remote; got \"" + type + "\"");
}

// Small rotation about a random axis with a normally distributed angle.
Eigen::Matrix3d randomRotation(std::mt19937_64& rng, double sigma_rad) {
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Vector3d axis(n(rng), n(rng), n(rng));
    if (axis.norm() < 1e-12) axis = Eigen::Vector3d::UnitZ();
    return Eigen::AngleAxisd(sigma_rad * n(rng), axis.normalized()).toRotationMatrix();
}

}  // namespace

PoseSimulatorSettings parsePoseSimulatorSettings(const PluginConfig& config, const std::vector<ToolDefinition>& tools) {
    const config::Json json = config::parseJson(config.params_json, config.where());
    const config::JsonReader root(json, config.source, config.pointer);
    root.expectObject({"mode", "rate_hz", "realtime", "seed", "noise", "dropout_probability", "cameras", "motions",
                     "remote"});
    if (auto mode = root.optionalString("mode"); mode && *mode != "pose") {
        root.fail("mode", "expected \"pose\" (this build simulates at pose level), got \"" + *mode + "\"");
    }
    PoseSimulatorSettings s;
    s.rate_hz = root.optionalNumber("rate_hz", s.rate_hz, 0.1, 10000.0);
    s.realtime = root.optionalBool("realtime", s.realtime);
    s.seed = static_cast<std::uint64_t>(root.optionalInteger("seed", 1, 0, INT64_MAX));
    if (auto noise = root.optionalChild("noise")) {
        noise->expectObject({"position_mm", "rotation_deg"});
        s.noise.position_mm = noise->optionalNumber("position_mm", s.noise.position_mm, 0.0, 100.0);
        s.noise.rotation_deg = noise->optionalNumber("rotation_deg", s.noise.rotation_deg, 0.0, 90.0);
    }
    s.dropout_probability = root.optionalNumber("dropout_probability", 0.0, 0.0, 1.0);
    if (root.has("cameras")) {
        s.cameras.clear();
        for (const auto& c : root.array("cameras")) s.cameras.push_back(c.asString());
    }
    if (auto remote = root.optionalString("remote")) {
        if (remote->empty()) root.fail("remote", "expected a channel name");
        s.remote = remoteChannel(*remote);
    }
    for (const auto& m : root.array("motions")) {
        const std::string name = m.requiredString("tool");
        const ToolDefinition* tool = nullptr;
        for (const auto& t : tools) {
            if (t.name == name) tool = &t;
        }
        if (!tool) m.fail("tool", "no tool named '" + name + "' in the site's tools");
        for (const auto& existing : s.scripts) {
            if (existing.tool == name) m.fail("tool", "a second motion for tool '" + name + "'");
        }
        s.scripts.push_back({name, readMotion(m, *tool, s.remote)});
    }
    for (const auto& t : tools) {
        bool scripted = false;
        for (const auto& sc : s.scripts) scripted = scripted || sc.tool == t.name;
        if (!scripted) root.fail("motions", "no motion for tool '" + t.name + "'");
    }
    return s;
}

PoseSimulator::PoseSimulator(PoseSimulatorSettings settings) : settings_(std::move(settings)) {}

const ToolScript& PoseSimulator::script(const std::string& tool) const {
    for (const auto& s : settings_.scripts) {
        if (s.tool == tool) return s;
    }
    throw Error("simulator: no motion for tool '" + tool + "'");
}

Eigen::Isometry3d PoseSimulator::truth(const std::string& tool, std::uint64_t index) const {
    return script(tool).motion->poseAt(static_cast<double>(index) / settings_.rate_hz);
}

TrackingFrame PoseSimulator::frame(std::uint64_t index) const {
    std::seed_seq seq{settings_.seed, static_cast<std::uint64_t>(index), std::uint64_t{0x5eed}};
    std::mt19937_64 rng(seq);
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    TrackingFrame f;
    f.timestamp.frame_index = index;
    if (settings_.remote) {
        if (const auto fault = settings_.remote->fault()) throw DeviceError("simulator: " + *fault);
    }
    const std::set<std::string> blocked = settings_.remote ? settings_.remote->blocked() : std::set<std::string>{};
    std::vector<std::string> seeing;
    for (const auto& c : settings_.cameras) {
        const bool off = blocked.count(c) > 0;
        f.cameras[c] = off ? CameraStatus::BLOCKED : CameraStatus::OK;
        if (!off) seeing.push_back(c);
    }
    const double t = static_cast<double>(index) / settings_.rate_hz;
    for (const auto& sc : settings_.scripts) {
        ToolPose tp;
        tp.name = sc.tool;
        if (u(rng) < settings_.dropout_probability) {
            tp.status = ToolStatus::MISSING;
            f.tools.push_back(tp);
            continue;
        }
        Eigen::Isometry3d pose = sc.motion->poseAt(t);
        pose.linear() = randomRotation(rng, settings_.noise.rotation_deg * std::numbers::pi / 180.0) * pose.linear();
        pose.translation() += settings_.noise.position_mm * Eigen::Vector3d(n(rng), n(rng), n(rng));
        if (seeing.size() < 2) {
            tp.status = ToolStatus::MISSING;
            f.tools.push_back(tp);
            continue;
        }
        tp.status = seeing.size() < settings_.cameras.size() ? ToolStatus::DEGRADED : ToolStatus::OK;
        tp.pose = RigidTransform(sc.tool, frames::kTracker, pose);
        tp.cameras_used = seeing;
        f.tools.push_back(tp);
    }
    return f;
}

}  // namespace trident::simulation
