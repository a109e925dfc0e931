#include "trident/detection/blob.hpp"

#include <cmath>

namespace trident::detection {

const char* toString(RejectReason reason) {
    switch (reason) {
        case RejectReason::None: return "accepted";
        case RejectReason::TooSmall: return "too small";
        case RejectReason::TooLarge: return "too large";
        case RejectReason::Border: return "at the border";
        case RejectReason::Elongated: return "elongated";
        case RejectReason::SaturatedPlateau: return "saturated plateau";
    }
    return "?";
}

Eigen::Vector2d ellipseAxes(double var_x, double var_y, double cov_xy) {
    const double a = var_x + 1.0 / 12.0, b = var_y + 1.0 / 12.0;
    const double mean = 0.5 * (a + b), d = std::sqrt(0.25 * (a - b) * (a - b) + cov_xy * cov_xy);
    // A uniform ellipse of semi-axis s has variance s^2 / 4 along it: full axis = 4 sqrt(lambda).
    return {4.0 * std::sqrt(mean + d), 4.0 * std::sqrt(std::max(mean - d, 0.0))};
}

RejectReason precheckBlob(double area, const BBox& bbox, const DetectionParams& params, int image_width,
                          int image_height) {
    if (area < params.min_area) return RejectReason::TooSmall;
    if (area > params.max_area) return RejectReason::TooLarge;
    const int m = params.border_margin;
    if (bbox.x < m || bbox.y < m || bbox.x + bbox.width > image_width - m ||
        bbox.y + bbox.height > image_height - m)
        return RejectReason::Border;
    return RejectReason::None;
}

RejectReason classifyBlob(const Blob& blob, const DetectionParams& params, int image_width, int image_height) {
    if (const RejectReason r = precheckBlob(blob.area, blob.bbox, params, image_width, image_height);
        r != RejectReason::None)
        return r;
    if (!(blob.major <= params.max_elongation * blob.minor)) return RejectReason::Elongated;
    if (params.reject_saturated_plateaus && blob.saturated_pixels > params.max_saturated_pixels)
        return RejectReason::SaturatedPlateau;
    return RejectReason::None;
}

}  // namespace trident::detection
