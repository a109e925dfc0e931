#include "trident/gui/qa_driver.hpp"

#include <numbers>
#include <random>

#include "trident/config/json_reader.hpp"
#include "trident/simulation/pose_simulator.hpp"

namespace trident::gui {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

std::optional<QaDriver> QaDriver::forSite(const kernel::SiteConfig& site, const std::string& instrument_tool,
                                          const std::string& reference_tool, std::string* why) {
    const auto fail = [&](const std::string& reason) -> std::optional<QaDriver> {
        if (why) *why = reason;
        return std::nullopt;
    };
    if (!site.tracker || site.tracker->plugin != "simulated_tracker") return fail("the site's tracker is not simulated_tracker");
    simulation::PoseSimulatorSettings settings;
    try {
        settings = simulation::parsePoseSimulatorSettings(site.tracker->config, site.tools);
    } catch (const std::exception& e) {
        return fail(std::string("the simulator's parameters: ") + e.what());
    }
    if (!settings.remote) return fail("the simulator has no \"remote\" channel");
    const auto params = config::parseJson(site.tracker->config.params_json, site.tracker->config.where());
    QaDriver d;
    d.channel_name_ = params.at("remote").get<std::string>();
    d.channel_ = settings.remote;
    d.tool_ = instrument_tool;
    bool remote_tool = false, have_ref = false;
    for (const auto& m : params.at("motions")) {
        if (m.value("tool", "") == instrument_tool && m.value("type", "") == "remote") remote_tool = true;
    }
    if (!remote_tool) return fail("the simulator does not play '" + instrument_tool + "' through the remote channel");
    for (const auto& t : site.tools) {
        if (t.name == instrument_tool) {
            if (!t.tip) return fail("tool '" + instrument_tool + "' has no tip");
            d.tip_ = *t.tip;
            d.axis_ = t.axis.value_or(Eigen::Vector3d(-t.tip->normalized())).normalized();
        }
    }
    for (const auto& sc : settings.scripts) {
        if (sc.tool == reference_tool) {
            d.reference_to_tracker_ = sc.motion->poseAt(0.0);
            have_ref = true;
        }
    }
    if (!have_ref) return fail("the simulator has no motion for the reference tool '" + reference_tool + "'");
    d.image_to_reference_ = Eigen::Isometry3d::Identity();
    d.image_to_reference_.translation() = -Eigen::Vector3d(20.0, -30.0, 15.0);
    d.pit_in_reference_ = Eigen::Vector3d(-45.0, 10.0, 0.0);
    return d;
}

Eigen::Isometry3d QaDriver::facing(const Eigen::Vector3d& direction, const Eigen::Vector3d& tip_tracker) const {
    // The tool's z towards the cameras (tracker -z) with its drill axis along `direction`.
    const Eigen::Matrix3d flip = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d r =
        Eigen::Quaterniond::FromTwoVectors(flip * axis_, direction.normalized()).toRotationMatrix() * flip;
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.linear() = r;
    m.translation() = tip_tracker - r * tip_;
    return m;
}

void QaDriver::rest() {
    const Eigen::Vector3d at = pitInTracker() + Eigen::Vector3d(-60.0, 0.0, -20.0);
    channel_->play(tool_, simulation::makeStatic(facing(Eigen::Vector3d(0, 0.3, 1), at)));
}

void QaDriver::pivot(double cone_deg, double period_s, double tip_shift_mm) {
    // Shaft (tip -> tool origin) about a direction towards the cameras.
    const Eigen::Vector3d tip = tip_ + tip_shift_mm * axis_;
    channel_->play(tool_, simulation::makePivot(pitInTracker(), tip, Eigen::Vector3d(0, -0.3, -1).normalized(),
                                                cone_deg, period_s));
}

void QaDriver::touch(const Eigen::Vector3d& point_image, double error_mm, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Vector3d off(n(rng), n(rng), n(rng));
    off = off.norm() > 1e-9 ? Eigen::Vector3d(off.normalized() * error_mm) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d at = imageToTracker() * point_image + off;
    channel_->play(tool_, simulation::makeStatic(facing(Eigen::Vector3d(0, 0.3, 1), at)));
}

double QaDriver::trace(const std::vector<Eigen::Vector3d>& points_image, double hold_s) {
    std::vector<Eigen::Isometry3d> poses;
    poses.reserve(points_image.size());
    for (const auto& p : points_image) poses.push_back(facing(Eigen::Vector3d(0, 0.3, 1), imageToTracker() * p));
    channel_->play(tool_, simulation::makeWaypoints(std::move(poses), hold_s));
    return static_cast<double>(points_image.size()) * hold_s;
}

void QaDriver::hover(const Eigen::Vector3d& entry_image, const Eigen::Vector3d& apex_image, double height_mm) {
    const Eigen::Isometry3d m = imageToTracker();
    const Eigen::Vector3d dir = m.linear() * (apex_image - entry_image).normalized();
    const Eigen::Vector3d at = m * entry_image - height_mm * dir;
    channel_->play(tool_, simulation::makeStatic(facing(dir, at)));
}

QaDrillTruth QaDriver::drill(const Eigen::Vector3d& entry_image, const Eigen::Vector3d& apex_image, double lateral_mm,
                             double angle_deg, double depth_error_mm, double speed_mm_s) {
    const Eigen::Vector3d plan_dir = (apex_image - entry_image).normalized();
    const Eigen::Vector3d side = plan_dir.unitOrthogonal();
    const Eigen::Vector3d tilt_axis = plan_dir.cross(side).normalized();
    QaDrillTruth truth;
    truth.entry_mm = entry_image + lateral_mm * side;
    const Eigen::Vector3d dir = Eigen::AngleAxisd(angle_deg * kDeg, tilt_axis) * plan_dir;
    const double depth = (apex_image - entry_image).norm() + depth_error_mm;
    truth.apex_mm = truth.entry_mm + depth * dir;
    const Eigen::Isometry3d m = imageToTracker();
    const Eigen::Vector3d dir_t = m.linear() * dir, entry_t = m * truth.entry_mm;
    const Eigen::Isometry3d pose = facing(dir_t, entry_t);
    channel_->play(tool_, simulation::makeDrill(entry_t, dir_t, tip_, pose.linear(), depth, speed_mm_s));
    last_drill_ = truth;
    return truth;
}

void QaDriver::wander() {
    const Eigen::Isometry3d m = imageToTracker();
    const Eigen::Isometry3d pose = facing(Eigen::Vector3d(0, 0.3, 1), m * Eigen::Vector3d(-15, 20, 10));
    channel_->play(tool_, simulation::makeRandomSmooth(pose.translation(), Eigen::Vector3d(15, 10, 8), pose.linear(),
                                                       8.0, 0.3, 5));
}

void QaDriver::disconnectTracker(bool disconnected) {
    channel_->setFault(disconnected ? "QA console: the tracker's cable was pulled" : "");
}

bool QaDriver::trackerDisconnected() const { return channel_->fault().has_value(); }

void QaDriver::blockCamera(const std::string& camera, bool blocked) { channel_->setBlocked(camera, blocked); }

bool QaDriver::cameraBlocked(const std::string& camera) const { return channel_->blocked().count(camera) > 0; }

}  // namespace trident::gui
