#include "trident/navigation/navigator.hpp"

#include <algorithm>
#include <sstream>

namespace trident::navigation {

const char* toString(GuidanceState s) {
    switch (s) {
        case GuidanceState::VALID: return "VALID";
        case GuidanceState::DEGRADED: return "DEGRADED";
        case GuidanceState::INVALID: return "INVALID";
    }
    return "INVALID";
}

namespace {

// The reference template's tool frame is the registration's reference frame (identity, declared by name).
RigidTransform referenceToolToReference(const std::string& reference_tool) {
    return RigidTransform(reference_tool, frames::kReference);
}

}  // namespace

RigidTransform instrumentToImage(const RigidTransform& reference_to_image, const RigidTransform& reference_pose,
                                 const RigidTransform& instrument_pose, const std::string& reference_tool) {
    // Left to right, as the matrices always were multiplied: the same numbers, bit for bit.
    return reference_to_image * referenceToolToReference(reference_tool) * reference_pose.inverse() * instrument_pose;
}

RigidTransform instrumentToReference(const RigidTransform& reference_pose, const RigidTransform& instrument_pose,
                                     const std::string& reference_tool) {
    return referenceToolToReference(reference_tool) * reference_pose.inverse() * instrument_pose;
}

FramedPoint instrumentTip(const RigidTransform& tool_to_image, const InstrumentModel& instrument) {
    return tool_to_image * FramedPoint{instrument.tool, instrument.tip_mm};
}

Eigen::Vector3d instrumentAxis(const RigidTransform& tool_to_image, const InstrumentModel& instrument) {
    if (tool_to_image.from() != instrument.tool) {
        throw FrameMismatchError("cannot apply " + tool_to_image.describe() + " to the axis of instrument '" +
                                 instrument.name + "', in '" + instrument.tool + "'");
    }
    return tool_to_image.applyToVector(instrument.axis);
}

Navigator::Navigator(InstrumentModel instrument, RigidTransform reference_to_image, PlannedAxis plan,
                     NavigatorOptions options, kernel::EventBus* events)
    : instrument_(std::move(instrument)),
      reference_to_image_(std::move(reference_to_image)),
      plan_(plan),
      options_(std::move(options)),
      events_(events) {
    if (reference_to_image_.from() != frames::kReference || reference_to_image_.to() != frames::kImage) {
        throw FrameMismatchError("navigation needs the registration reference->image, got " +
                                 reference_to_image_.describe());
    }
    if (plan_.length() <= 0.0) throw ConfigError("plan", "entry and apex coincide");
}

void Navigator::raise(NavigationFrame& out, Alarm alarm) { out.alarms.push_back(std::move(alarm)); }

namespace {

const ToolPose* findTool(const TrackingFrame& frame, const std::string& name) {
    for (const auto& t : frame.tools) {
        if (t.name == name) return &t;
    }
    return nullptr;
}

std::string fmt(double v) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(2);
    s << v;
    return s.str();
}

}  // namespace

void Navigator::checkPath(NavigationFrame& out, const GuidanceValues& g) {
    if (std::abs(g.depth_to_apex_mm) <= options_.apex_warning_mm || g.depth_to_apex_mm < 0.0) {
        raise(out, {"apex_near", g.depth_to_apex_mm < 0.0 ? kernel::Severity::Alarm : kernel::Severity::Warning,
                    g.depth_to_apex_mm < 0.0 ? "past the planned apex by " + fmt(-g.depth_to_apex_mm) + " mm"
                                             : fmt(g.depth_to_apex_mm) + " mm to the planned apex"});
    }
    if (!options_.nerve_canal_mm.empty()) {
        // The path the drill is on, from the entry depth to the planned apex depth.
        const double remaining = std::max(0.0, g.depth_to_apex_mm);
        const Eigen::Vector3d path_end = g.tip_mm + remaining * g.axis;
        const double clearance = segmentToPolylineDistance(g.tip_mm, path_end, options_.nerve_canal_mm) -
                                 options_.nerve_canal_radius_mm - options_.implant_radius_mm;
        if (clearance < options_.nerve_margin_mm) {
            raise(out, {"nerve_margin", kernel::Severity::Alarm,
                        "drill path " + fmt(clearance) + " mm from the nerve canal (margin " +
                            fmt(options_.nerve_margin_mm) + " mm)"});
        }
    }
}

NavigationFrame Navigator::update(const TrackingFrame& frame, SteadyClock::time_point now) {
    NavigationFrame out;
    out.timestamp = frame.timestamp;
    std::vector<std::string> reasons;

    for (const auto& [camera, status] : frame.cameras) {
        if (status != CameraStatus::OK) {
            raise(out, {"camera_" + camera, kernel::Severity::Warning,
                        std::string("camera ") + camera + " " + std::string(toString(status)) +
                            ": tracking from the remaining cameras"});
        }
    }
    const ToolPose* instrument = findTool(frame, options_.instrument_tool);
    const ToolPose* reference = findTool(frame, options_.reference_tool);
    const auto check = [&](const ToolPose* t, const std::string& name, const char* alarm) {
        if (!t || !t->pose) {
            raise(out, {alarm, kernel::Severity::Alarm, name + " not tracked: guidance invalid"});
            reasons.push_back(name + " missing");
            return false;
        }
        if (!isUsable(t->status)) {
            raise(out, {alarm, kernel::Severity::Alarm,
                        name + " " + std::string(toString(t->status)) + ": guidance invalid"});
            reasons.push_back(name + " " + std::string(toString(t->status)));
            return true;  // a pose exists: values are computed but never shown as valid
        }
        return true;
    };
    const bool have_instrument = check(instrument, options_.instrument_tool, "instrument_missing");
    const bool have_reference = check(reference, options_.reference_tool, "reference_missing");

    const double age_ms = std::chrono::duration<double, std::milli>(now - frame.timestamp.time).count();
    const bool stale = age_ms > options_.stale_after_ms;
    if (stale) {
        raise(out, {"stale", kernel::Severity::Alarm,
                    "pose is " + fmt(age_ms) + " ms old (limit " + fmt(options_.stale_after_ms) + " ms)"});
        reasons.push_back("STALE");
    }

    bool frames_chain = true;
    if (have_instrument && have_reference) {
        // tool -> tracker, then tracker -> reference (head movement compensated), then reference -> image, each
        // transform with the frames it was made with; a chain that does not close is refused, never computed.
        std::optional<GuidanceValues> g;
        try {
            const RigidTransform tool_to_image =
                instrumentToImage(reference_to_image_, *reference->pose, *instrument->pose, options_.reference_tool);
            const FramedPoint tip = instrumentTip(tool_to_image, instrument_);
            g = computeGuidance(tip.p, instrumentAxis(tool_to_image, instrument_), plan_);
        } catch (const FrameMismatchError& e) {
            frames_chain = false;
            raise(out, {"frame_mismatch", kernel::Severity::Alarm,
                        std::string("frame mismatch: ") + e.what() + ": guidance invalid"});
            reasons.push_back(std::string("frame mismatch: ") + e.what());
        }
        if (g) checkPath(out, *g);
        out.guidance = g;
    }

    const bool usable = have_instrument && have_reference && frames_chain && isUsable(instrument->status) &&
                        isUsable(reference->status) && !stale;
    if (!usable) {
        out.state = GuidanceState::INVALID;
    } else if (instrument->status == ToolStatus::OK && reference->status == ToolStatus::OK) {
        out.state = GuidanceState::VALID;
    } else {
        out.state = GuidanceState::DEGRADED;
        reasons.push_back(options_.instrument_tool + " " + std::string(toString(instrument->status)) + ", " +
                          options_.reference_tool + " " + std::string(toString(reference->status)));
    }
    for (std::size_t i = 0; i < reasons.size(); ++i) out.reason += (i ? "; " : "") + reasons[i];

    // Events on change: an alarm when it appears, an info when it clears.
    std::vector<std::string> now_active;
    for (const auto& a : out.alarms) now_active.push_back(a.name);
    if (events_) {
        for (const auto& a : out.alarms) {
            if (std::find(active_.begin(), active_.end(), a.name) == active_.end()) {
                events_->publish({"alarm", a.name, a.severity, a.message, frame.timestamp});
            }
        }
        for (const auto& name : active_) {
            if (std::find(now_active.begin(), now_active.end(), name) == now_active.end()) {
                events_->publish({"alarm_cleared", name, kernel::Severity::Info, name + " cleared", frame.timestamp});
            }
        }
    }
    active_ = std::move(now_active);
    return out;
}

}  // namespace trident::navigation
