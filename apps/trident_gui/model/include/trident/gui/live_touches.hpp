#pragma once
// Touches taken live in the Register step: the instrument's tip relative to the reference template,
// from each new tracking snapshot, through the same detector as recordings (igt::TouchDetector: the
// tolerance follows the pointer's jitter at rest, a wobbling tip in a divot is one touch, repeated
// touches merge). The chain reference^-1 * instrument is composed with its frames checked.
#include <Eigen/Core>
#include <optional>
#include <string>

#include "trident/gui/tracking_service.hpp"
#include "trident/igt/touch_detector.hpp"

namespace trident::gui {

class LiveTouches {
public:
    LiveTouches(std::string instrument_tool, std::string reference_tool, igt::TouchOptions options = {});

    // Feeds the snapshot's latest frame once (a snapshot of the same frame again is ignored): the tip when
    // both tools are fresh and usable, else a gap. Returns the touch that this sample ended, if any.
    // `tip_mm` is the calibrated tip in the instrument tool's frame.
    std::optional<igt::TouchUpdate> update(const TrackingSnapshot& snapshot, const Eigen::Vector3d& tip_mm);
    // The touch in progress (the tip still within the tolerance for at least the stillness window).
    std::optional<igt::Touch> current() const { return detector_.current(); }
    double toleranceMm() const { return detector_.toleranceMm(); }
    // The time of the latest sample on the touches' clock (Touch::begin_s, end_s); 0 before the first.
    double lastSampleS() const { return last_t_s_; }
    void reset();

private:
    std::string instrument_tool_, reference_tool_;
    igt::TouchOptions options_;
    igt::TouchDetector detector_;
    std::optional<std::uint64_t> last_frame_;
    SteadyClock::time_point t0_{};
    double last_t_s_ = 0.0;
};

}  // namespace trident::gui
