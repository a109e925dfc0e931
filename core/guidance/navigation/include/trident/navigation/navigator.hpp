#pragma once
// The navigation engine (paper section 2.4, BRIEF section 2.7). Each tracking frame: the drill tip and
// axis relative to the reference template (head movement compensated) -> the image frame through the
// registration -> guidance against the plan, with a validity that is never better than the poses it
// was computed from, and alarms on the event bus.
#include <optional>
#include <string>
#include <vector>

#include "trident/kernel/events.hpp"
#include "trident/navigation/guidance.hpp"
#include "trident/sdk/instrument.hpp"
#include "trident/sdk/tracker.hpp"

namespace trident::navigation {

// VALID: both poses usable from every camera. DEGRADED: usable, but from fewer cameras (guidance goes
// on and says so). INVALID: never shown as live guidance (reason says why).
enum class GuidanceState { VALID, DEGRADED, INVALID };
const char* toString(GuidanceState s);

struct NavigatorOptions {
    std::string instrument_tool = "handpiece";  // tracked tool carrying the drill
    std::string reference_tool = "reference";   // reference template on the jaw
    double stale_after_ms = 100.0;              // a pose older than this is STALE
    double apex_warning_mm = 1.0;               // alarm when the tip is within this of the apex depth
    std::vector<Eigen::Vector3d> nerve_canal_mm;  // image frame centreline; empty: no nerve alarm
    double nerve_canal_radius_mm = 0.0;
    double nerve_margin_mm = 2.0;                 // the planner's margin
    double implant_radius_mm = 0.0;               // the path's radius when checking the nerve margin
};

struct Alarm {
    std::string name;  // camera_<name>, instrument_missing, reference_missing, stale, frame_mismatch, apex_near,
                       // nerve_margin
    kernel::Severity severity = kernel::Severity::Warning;
    std::string message;
};

struct NavigationFrame {
    Timestamp timestamp;
    GuidanceState state = GuidanceState::INVALID;
    std::string reason;                    // why not VALID
    std::optional<GuidanceValues> guidance;  // present whenever both poses exist (valid or not)
    std::vector<Alarm> alarms;
};

// The chain of docs/architecture.md section 7, composed with frame checks (RigidTransform::operator*):
//   instrument tool -> image = (reference -> image) * (reference tool -> tracker)^-1 * (instrument tool -> tracker)
// `reference_to_image` is the registration, frames::kReference -> frames::kImage; `reference_pose` and
// `instrument_pose` are the tools' poses as the tracker reported them ("<tool>" -> "tracker"). The reference
// template's tool frame is the registration's reference frame: when the reference tool is not called
// "reference", its frame `reference_tool` is declared equal to frames::kReference here, the one place a frame
// is renamed. Throws FrameMismatchError when the frames do not chain (a pose in another frame, a pose of
// another tool, a registration from another frame); the result's from() is the instrument tool's frame.
RigidTransform instrumentToImage(const RigidTransform& reference_to_image, const RigidTransform& reference_pose,
                                 const RigidTransform& instrument_pose, const std::string& reference_tool);
// The first part of that chain: instrument tool -> reference = (reference tool -> tracker)^-1 * (instrument tool ->
// tracker), with the reference tool's frame declared to be frames::kReference as above (fiducial touches, the
// registration's moving points). Throws FrameMismatchError when the frames do not chain.
RigidTransform instrumentToReference(const RigidTransform& reference_pose, const RigidTransform& instrument_pose,
                                     const std::string& reference_tool);

// A tip or an axis of the instrument model (in the "<instrument tool>" frame) mapped by `tool_to_image`;
// throws FrameMismatchError when tool_to_image.from() is not `instrument.tool`.
FramedPoint instrumentTip(const RigidTransform& tool_to_image, const InstrumentModel& instrument);
Eigen::Vector3d instrumentAxis(const RigidTransform& tool_to_image, const InstrumentModel& instrument);

class Navigator {
public:
    // reference_to_image: the registration (reference template frame -> image frame); anything else throws
    // FrameMismatchError. The instrument's tip and axis are in the frame of `instrument.tool`.
    // update() never throws for frames: a pose whose frames do not chain with the registration and the
    // instrument model (e.g. reported in another frame than "tracker", or an instrument model calibrated on
    // another tool than options.instrument_tool) gives INVALID guidance without values, the reason
    // "frame mismatch: ..." and the alarm frame_mismatch.
    Navigator(InstrumentModel instrument, RigidTransform reference_to_image, PlannedAxis plan,
              NavigatorOptions options = {}, kernel::EventBus* events = nullptr);

    // `now` is the time the guidance is shown; the frame is STALE when older than stale_after_ms.
    NavigationFrame update(const TrackingFrame& frame, SteadyClock::time_point now);
    // As above with now = the frame's own time (replay, simulation).
    NavigationFrame update(const TrackingFrame& frame) { return update(frame, frame.timestamp.time); }

    const InstrumentModel& instrument() const { return instrument_; }
    const RigidTransform& referenceToImage() const { return reference_to_image_; }
    const PlannedAxis& plan() const { return plan_; }
    const NavigatorOptions& options() const { return options_; }

private:
    void raise(NavigationFrame& out, Alarm alarm);
    void checkPath(NavigationFrame& out, const GuidanceValues& g);  // apex and nerve alarms

    InstrumentModel instrument_;
    RigidTransform reference_to_image_;
    PlannedAxis plan_;
    NavigatorOptions options_;
    kernel::EventBus* events_;
    std::vector<std::string> active_;  // alarms raised last frame (events are published on change)
};

}  // namespace trident::navigation
