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
    std::string name;  // camera_blocked, instrument_missing, reference_missing, stale, apex_near, nerve_margin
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

class Navigator {
public:
    // reference_to_image: the registration (reference template frame -> image frame).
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

    InstrumentModel instrument_;
    RigidTransform reference_to_image_;
    PlannedAxis plan_;
    NavigatorOptions options_;
    kernel::EventBus* events_;
    std::vector<std::string> active_;  // alarms raised last frame (events are published on change)
};

}  // namespace trident::navigation
