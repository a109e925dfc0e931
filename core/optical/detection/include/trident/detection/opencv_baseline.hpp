#pragma once
// The OpenCV baseline of the full-frame detector (library trident_detection_opencv), kept for the
// benchmark and as an independent check: cv::threshold + cv::connectedComponentsWithStats + cv::moments
// of each component's grey ROI, with the same threshold (shared background estimate), weighting and
// rejection rules as Detector::detect, so its blob set equals the hand-written one. Blob order may
// differ (label order). Allocates per frame; not for the hot path.
#include "trident/detection/result.hpp"

namespace trident::detection {

DetectionResult detectOpenCV(const Image& image, const DetectionParams& params);

// OpenCV's own worker threads (cv::setNumThreads); benchmarks compare on one core.
void setOpenCvThreads(int threads);

}  // namespace trident::detection
