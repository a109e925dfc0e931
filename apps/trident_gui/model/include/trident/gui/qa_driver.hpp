#pragma once
// QA mode: the simulated operator of a QA site. With the pose-level simulator listening on a remote
// channel (core/simulator/simulation/remote.hpp) and the handpiece on a "remote" motion, the QA console of the
// app makes the simulated hand do the procedure: pivot in the calibration pit, touch a fiducial, hover
// over the entry, drill along the plan with a chosen deviation, step away; and blocks cameras.
//
// The scene's truth: the reference template's pose is the one the site scripts (static); the jaw (the
// CBCT's image frame) is mounted on the template at `image_to_reference` (default: the reference origin
// sits 30 mm anterior and 15 mm above the image origin, axes parallel); the pit is on the template at
// `pit_in_reference`. So every target the QA hand reaches is computed from the phantom's truth or from the
// plan, never from what the app measured.
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "trident/kernel/site_config.hpp"
#include "trident/simulation/remote.hpp"

namespace trident::gui {

struct QaDrillTruth {
    Eigen::Vector3d entry_mm = Eigen::Vector3d::Zero();  // image frame, where the drill really went
    Eigen::Vector3d apex_mm = Eigen::Vector3d::Zero();
};

class QaDriver {
public:
    // A driver when the site's tracker is simulated_tracker with a "remote" channel and a remote motion for
    // `instrument_tool`; otherwise nullopt and `why` says what is missing.
    static std::optional<QaDriver> forSite(const kernel::SiteConfig& site, const std::string& instrument_tool,
                                           const std::string& reference_tool, std::string* why = nullptr);

    const std::string& channelName() const { return channel_name_; }
    Eigen::Isometry3d referenceToTracker() const { return reference_to_tracker_; }
    Eigen::Isometry3d imageToReference() const { return image_to_reference_; }
    void setImageToReference(const Eigen::Isometry3d& m) { image_to_reference_ = m; }
    Eigen::Isometry3d imageToTracker() const { return reference_to_tracker_ * image_to_reference_; }
    Eigen::Vector3d pitInTracker() const { return reference_to_tracker_ * pit_in_reference_; }

    // Holds the handpiece still, 60 mm beside the pit, facing the cameras.
    void rest();
    // Pivots the tip in the pit: the shaft sweeps a cone of `cone_deg` once per `period_s`. With
    // `tip_shift_mm` a ball drill of another length is in the chuck: its tip is that far along the true axis
    // from the true tip (negative: a shorter drill), e.g. for the axis calibration's short and long drills.
    void pivot(double cone_deg = 25.0, double period_s = 3.0, double tip_shift_mm = 0.0);
    // The truth of the handpiece (tool frame): the mounted drill's tip and the drill axis (unit, to the tip).
    const Eigen::Vector3d& trueTip() const { return tip_; }
    const Eigen::Vector3d& trueAxis() const { return axis_; }
    // Holds the tip on an image-frame point (a fiducial), `error_mm` off it in a direction seeded by `seed`.
    void touch(const Eigen::Vector3d& point_image, double error_mm = 0.0, unsigned seed = 0);
    // Steps the tip over image-frame points (a trace of the teeth), holding each for `hold_s`, the pointer
    // facing the cameras; then it stays on the last. Returns how long the trace takes (seconds).
    double trace(const std::vector<Eigen::Vector3d>& points_image, double hold_s = 0.01);
    // Holds the tip `height_mm` above the entry on the planned axis, aligned with it.
    void hover(const Eigen::Vector3d& entry_image, const Eigen::Vector3d& apex_image, double height_mm = 5.0);
    // Drills from the planned entry moved `lateral_mm` sideways, along the planned axis tilted by `angle_deg`,
    // `depth_error_mm` deeper than planned, at `speed_mm_s` (down and back up, repeatedly). Returns the truth.
    QaDrillTruth drill(const Eigen::Vector3d& entry_image, const Eigen::Vector3d& apex_image, double lateral_mm = 0.0,
                       double angle_deg = 0.0, double depth_error_mm = 0.0, double speed_mm_s = 4.0);
    // The truth of the last drill() (nullopt before any).
    const std::optional<QaDrillTruth>& lastDrill() const { return last_drill_; }
    // A smooth random motion of the handpiece around the jaw (display benchmarks).
    void wander();
    // Simulates a tracker disconnect (the simulator's frames throw a DeviceError) until cleared.
    void disconnectTracker(bool disconnected);
    bool trackerDisconnected() const;
    void blockCamera(const std::string& camera, bool blocked);
    bool cameraBlocked(const std::string& camera) const;
    std::uint64_t plays() const { return channel_->plays(); }
    // Simulator seconds the hand's current motion has been played (nullopt before any).
    std::optional<double> playedSeconds() const { return channel_->playedSeconds(tool_); }

private:
    QaDriver() = default;
    Eigen::Isometry3d facing(const Eigen::Vector3d& direction_tracker, const Eigen::Vector3d& tip_tracker) const;

    std::shared_ptr<simulation::RemoteChannel> channel_;
    std::string channel_name_, tool_;
    Eigen::Vector3d tip_ = Eigen::Vector3d::Zero(), axis_ = Eigen::Vector3d::UnitZ();  // tool frame (truth)
    Eigen::Isometry3d reference_to_tracker_ = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d image_to_reference_ = Eigen::Isometry3d::Identity();
    Eigen::Vector3d pit_in_reference_ = Eigen::Vector3d::Zero();
    std::optional<QaDrillTruth> last_drill_;
};

}  // namespace trident::gui
