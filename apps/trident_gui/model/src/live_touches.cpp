#include "trident/gui/live_touches.hpp"

#include <chrono>

namespace trident::gui {

LiveTouches::LiveTouches(std::string instrument_tool, std::string reference_tool, igt::TouchOptions options)
    : instrument_tool_(std::move(instrument_tool)),
      reference_tool_(std::move(reference_tool)),
      options_(options),
      detector_(options) {}

void LiveTouches::reset() {
    detector_ = igt::TouchDetector(options_);
    last_frame_.reset();
    last_t_s_ = 0.0;
}

std::optional<igt::TouchUpdate> LiveTouches::update(const TrackingSnapshot& snapshot, const Eigen::Vector3d& tip_mm) {
    if (snapshot.frames == 0 || (last_frame_ && *last_frame_ == snapshot.frame_index)) return std::nullopt;
    if (!last_frame_) t0_ = snapshot.frame_time;
    last_frame_ = snapshot.frame_index;
    const double t = std::chrono::duration<double>(snapshot.frame_time - t0_).count();
    last_t_s_ = t;
    const auto* instrument = snapshot.tool(instrument_tool_);
    const auto* reference = snapshot.tool(reference_tool_);
    if (!instrument || !reference || !instrument->pose || !reference->pose) return detector_.addNoPose(t);
    // "<instrument>" -> "tracker", then "tracker" -> "reference": a pose in another frame throws here.
    const RigidTransform instrument_to_reference = reference->pose->inverse() * *instrument->pose;
    const FramedPoint tip = instrument_to_reference * FramedPoint{instrument_tool_, tip_mm};
    return detector_.addTip(t, tip.p, "frame " + std::to_string(snapshot.frame_index));
}

}  // namespace trident::gui
