#pragma once
// Robust per-frame background level, read noise and threshold from a sparse sample of pixels.
#include <cstdint>
#include <vector>

#include "trident/detection/blob.hpp"

namespace trident::detection {

struct BackgroundEstimate {
    double level = 0.0;               // DN, 3-sigma-clipped mean around the median
    double sigma = 0.0;               // DN, clipped standard deviation (corrected for the clipping)
    double threshold = 0.0;           // DN: params.threshold (Absolute) or the auto threshold
    double bright_fraction = 0.0;     // of the samples above threshold
    double saturated_fraction = 0.0;  // of the samples >= saturation level
    int samples = 0;
    bool saturated = false;           // a fraction > max_bright_fraction, or level > max_background
};

// About 2000 pixels on a regular grid over the frame (the same samples every call); none when the
// image is empty or has fewer bytes than its size needs.
void sampleGrid(const Image& image, std::vector<std::uint16_t>& samples);

// Statistics of the samples and the threshold for `params`. Sorts `samples` in place (radix sort,
// using spare capacity as scratch: no allocation once the vector has grown).
BackgroundEstimate estimateFromSamples(std::vector<std::uint16_t>& samples, const DetectionParams& params,
                                       PixelFormat format);

// Local background of a blob: mean of the pixels <= threshold on the 1-px outline of `bbox` grown by
// `ring` px (clipped to the image); `threshold` when there are none.
double localBackground(const Image& image, const BBox& bbox, int ring, double threshold);

// sampleGrid + estimateFromSamples (allocates; the Detector reuses its own buffer).
BackgroundEstimate estimateBackground(const Image& image, const DetectionParams& params);

}  // namespace trident::detection
