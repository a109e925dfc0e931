#include "trident/detection/result.hpp"

#include <cstdio>
#include <utility>

namespace trident::detection {

const char* toString(DetectionStatus status) {
    switch (status) {
        case DetectionStatus::OK: return "OK";
        case DetectionStatus::NO_BLOBS: return "NO_BLOBS";
        case DetectionStatus::TOO_MANY_BLOBS: return "TOO_MANY_BLOBS";
        case DetectionStatus::SATURATED: return "SATURATED";
        case DetectionStatus::BAD_IMAGE: return "BAD_IMAGE";
        case DetectionStatus::BAD_PARAMS: return "BAD_PARAMS";
    }
    return "?";
}

void RejectCounts::add(RejectReason reason) {
    switch (reason) {
        case RejectReason::None: break;
        case RejectReason::TooSmall: ++too_small; break;
        case RejectReason::TooLarge: ++too_large; break;
        case RejectReason::Border: ++border; break;
        case RejectReason::Elongated: ++elongated; break;
        case RejectReason::SaturatedPlateau: ++saturated_plateau; break;
    }
}

void DetectionResult::clear() {
    status = DetectionStatus::NO_BLOBS;
    message.clear();
    blobs.clear();
    rejected = {};
    threshold = background = noise_sigma = 0.0;
    full_scan = true;
    prediction_match.clear();
    lost.clear();
}

bool validateInput(const Image& image, const DetectionParams& params, DetectionResult& result) {
    if (std::string problem = params.validate(); !problem.empty()) {
        result.status = DetectionStatus::BAD_PARAMS;
        result.message = "bad detection parameters: " + problem;
        return false;
    }
    char buf[160];
    if (image.empty()) {
        std::snprintf(buf, sizeof buf, "empty image (%d x %d, %zu bytes)", image.width, image.height,
                      image.bytes.size());
    } else if (image.width > 65535 || image.height > 65535) {
        std::snprintf(buf, sizeof buf, "image %d x %d too large (max 65535 a side)", image.width, image.height);
    } else if (const std::size_t expected = static_cast<std::size_t>(image.width) *
                                            static_cast<std::size_t>(image.height) *
                                            static_cast<std::size_t>(image.bytesPerPixel());
               image.bytes.size() != expected) {
        std::snprintf(buf, sizeof buf, "image %d x %d %s needs %zu bytes, has %zu", image.width, image.height,
                      image.format == PixelFormat::Mono8 ? "Mono8" : "Mono16", expected, image.bytes.size());
    } else {
        return true;
    }
    result.status = DetectionStatus::BAD_IMAGE;
    result.message = buf;
    return false;
}

void finishResult(DetectionResult& result) {
    if (result.status == DetectionStatus::NO_BLOBS && !result.blobs.empty()) result.status = DetectionStatus::OK;
    if (!result.message.empty()) return;
    char buf[256];
    int n = 0;
    const int blobs = static_cast<int>(result.blobs.size());
    switch (result.status) {
        case DetectionStatus::OK: n = std::snprintf(buf, sizeof buf, "%d blob%s", blobs, blobs == 1 ? "" : "s"); break;
        case DetectionStatus::NO_BLOBS:
            n = std::snprintf(buf, sizeof buf, "no blobs above threshold %.1f DN", result.threshold);
            break;
        case DetectionStatus::TOO_MANY_BLOBS:
            n = std::snprintf(buf, sizeof buf, "too many blobs: scan stopped after %d accepted", blobs);
            break;
        default: n = std::snprintf(buf, sizeof buf, "%s", toString(result.status)); break;
    }
    const RejectCounts& r = result.rejected;
    if (r.total() > 0 && n > 0) {
        n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), " (%d rejected:", r.total());
        const std::pair<int, const char*> parts[] = {{r.too_small, "too small"},
                                                     {r.too_large, "too large"},
                                                     {r.border, "at the border"},
                                                     {r.elongated, "elongated"},
                                                     {r.saturated_plateau, "saturated plateau"}};
        const char* sep = " ";
        for (const auto& [count, what] : parts) {
            if (count == 0 || n >= static_cast<int>(sizeof buf)) continue;
            n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), "%s%d %s", sep, count, what);
            sep = ", ";
        }
        if (n < static_cast<int>(sizeof buf)) std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), ")");
    }
    result.message = buf;
}

}  // namespace trident::detection
