#pragma once
// Tuning of the LED marker detector of the trinocular NIR tracker.
#include <string>

#include "trident/sdk/image.hpp"

namespace trident::detection {

enum class ThresholdMode {
    Absolute,  // `threshold` DN as given
    Auto,      // per frame: background level + max(auto_k * noise sigma, auto_min_contrast)
};

// Weight w = I - B of each blob pixel in the grey centroid (paper: "gray centroid method").
enum class CentroidWeighting {
    Threshold,        // B = the threshold: w falls continuously to 0 at the blob edge (most accurate)
    LocalBackground,  // B = mean of the non-bright pixels on a ring around the blob's bounding box
};

// All intensities are in DN of the image's own format (0..255 for Mono8, 0..65535 for Mono16).
// A pixel is "bright" when its value is strictly greater than the threshold.
struct DetectionParams {
    ThresholdMode threshold_mode = ThresholdMode::Auto;
    double threshold = 40.0;          // Absolute mode
    double auto_k = 8.0;              // Auto mode: multiples of the estimated read noise sigma
    double auto_min_contrast = 8.0;   // Auto mode: minimum threshold above the background level
    CentroidWeighting weighting = CentroidWeighting::Threshold;
    int background_ring = 2;          // LocalBackground: ring at this distance (px) outside the bbox

    int min_area = 10;                // px; smaller blobs are rejected (noise, faint reflections)
    int max_area = 500;               // px; larger blobs are rejected (hands, drapes, glare)
    double max_elongation = 2.0;      // major / minor ellipse axis; more is a streak or a merge
    bool reject_saturated_plateaus = false;
    int max_saturated_pixels = 12;    // with the flag: more pixels >= saturation_level is rejected
    double saturation_level = 0.0;    // 0 = format maximum (255 or 65535)
    int border_margin = 1;            // blobs whose bbox comes closer than this to the edge are rejected

    int max_blobs = 100;              // more accepted blobs: status TOO_MANY_BLOBS, scan stops
    double max_bright_fraction = 0.25;  // more of the frame bright or saturated: status SATURATED
    double max_background = 0.0;      // background level above this is SATURATED; 0 = half saturation

    double search_radius = 20.0;      // ROI mode: px around each predicted centre

    // Empty when valid, else what is wrong, naming the field.
    std::string validate() const;
};

// Saturation level in DN for the format (params.saturation_level, or the format maximum).
double saturationLevel(const DetectionParams& params, PixelFormat format);

}  // namespace trident::detection
