#include "trident/detection/params.hpp"

namespace trident::detection {

std::string DetectionParams::validate() const {
    // Written as !(a >= b) so that NaN fails too.
    if (threshold_mode == ThresholdMode::Absolute && !(threshold >= 0.0)) return "threshold must be >= 0";
    if (!(auto_k >= 0.0)) return "auto_k must be >= 0";
    if (!(auto_min_contrast >= 0.0)) return "auto_min_contrast must be >= 0";
    if (background_ring < 1) return "background_ring must be >= 1";
    if (min_area < 1) return "min_area must be >= 1";
    if (max_area < min_area) return "max_area must be >= min_area";
    if (!(max_elongation >= 1.0)) return "max_elongation must be >= 1";
    if (max_saturated_pixels < 0) return "max_saturated_pixels must be >= 0";
    if (!(saturation_level >= 0.0)) return "saturation_level must be >= 0";
    if (border_margin < 0) return "border_margin must be >= 0";
    if (max_blobs < 1) return "max_blobs must be >= 1";
    if (!(max_bright_fraction > 0.0 && max_bright_fraction <= 1.0)) return "max_bright_fraction must be in (0, 1]";
    if (!(max_background >= 0.0)) return "max_background must be >= 0";
    if (!(search_radius > 0.0)) return "search_radius must be > 0";
    return {};
}

double saturationLevel(const DetectionParams& params, PixelFormat format) {
    if (params.saturation_level > 0.0) return params.saturation_level;
    return format == PixelFormat::Mono8 ? 255.0 : 65535.0;
}

}  // namespace trident::detection
