#pragma once
// What a detection pass returns: accepted blobs, rejection counts, and a status the caller must check.
#include <string>
#include <vector>

#include "trident/detection/blob.hpp"

namespace trident::detection {

enum class DetectionStatus {
    OK,              // at least one blob accepted
    NO_BLOBS,        // nothing accepted (possibly some rejected)
    TOO_MANY_BLOBS,  // more than max_blobs accepted: the scan stopped; `blobs` holds the first max_blobs
    SATURATED,       // most of the image bright or saturated (sunlight) or the background too bright
    BAD_IMAGE,       // empty, byte count not width*height*bytesPerPixel, or dimension > 65535
    BAD_PARAMS,      // DetectionParams::validate() failed
};
const char* toString(DetectionStatus status);

struct RejectCounts {
    int too_small = 0, too_large = 0, border = 0, elongated = 0, saturated_plateau = 0;
    int total() const { return too_small + too_large + border + elongated + saturated_plateau; }
    void add(RejectReason reason);
};

struct DetectionResult {
    DetectionStatus status = DetectionStatus::NO_BLOBS;
    std::string message;       // human-readable, e.g. "7 blobs (3 rejected: 2 too small, 1 elongated)"
    std::vector<Blob> blobs;   // full scan: raster order of each blob's first pixel; ROI: by window
    RejectCounts rejected;
    double threshold = 0.0;    // DN used (bright: value > threshold)
    double background = 0.0;   // estimated background level, DN
    double noise_sigma = 0.0;  // estimated read noise, DN
    bool full_scan = true;     // false when only ROI windows were searched

    // ROI / tracked mode, one entry per prediction: index into `blobs` of the nearest blob within
    // search_radius, or -1 when lost; `lost` lists the lost predictions' indices.
    std::vector<int> prediction_match;
    std::vector<int> lost;

    bool ok() const { return status == DetectionStatus::OK; }
    void clear();  // keeps the vectors' capacity
};

// Checks image and params; on failure sets status BAD_IMAGE / BAD_PARAMS and the message.
bool validateInput(const Image& image, const DetectionParams& params, DetectionResult& result);
// Sets status OK / NO_BLOBS (unless already set to another status) and composes the message.
void finishResult(DetectionResult& result);

}  // namespace trident::detection
