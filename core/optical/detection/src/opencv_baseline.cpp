#include "trident/detection/opencv_baseline.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

#include "trident/detection/background.hpp"

namespace trident::detection {

DetectionResult detectOpenCV(const Image& image, const DetectionParams& params) {
    DetectionResult out;
    if (!validateInput(image, params, out)) return out;
    const BackgroundEstimate est = estimateBackground(image, params);
    out.threshold = est.threshold;
    out.background = est.level;
    out.noise_sigma = est.sigma;
    if (est.saturated) {
        out.status = DetectionStatus::SATURATED;
        out.message = "image saturated (sampled pixels)";
        finishResult(out);
        return out;
    }
    const bool mono8 = image.format == PixelFormat::Mono8;
    const cv::Mat src(image.height, image.width, mono8 ? CV_8UC1 : CV_16UC1,
                      const_cast<std::uint8_t*>(image.bytes.data()));
    // Bright: value > threshold (cv::threshold floors the threshold for integer images: the same set).
    cv::Mat binary;
    cv::threshold(src, binary, std::floor(est.threshold), mono8 ? 255.0 : 65535.0, cv::THRESH_BINARY);
    if (!mono8) binary.convertTo(binary, CV_8U, 1.0 / 257.0);
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);

    double bright = 0.0;
    for (int k = 1; k < n; ++k) bright += stats.at<int>(k, cv::CC_STAT_AREA);
    if (bright > params.max_bright_fraction * image.width * image.height) {
        out.status = DetectionStatus::SATURATED;
        out.message = "image saturated (bright pixels)";
        finishResult(out);
        return out;
    }
    const double sat = saturationLevel(params, image.format);
    for (int k = 1; k < n; ++k) {
        Blob b;
        b.area = stats.at<int>(k, cv::CC_STAT_AREA);
        b.bbox = {stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                  stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT)};
        RejectReason r = precheckBlob(b.area, b.bbox, params, image.width, image.height);
        if (r != RejectReason::None) {
            out.rejected.add(r);
            continue;
        }
        const cv::Rect rect(b.bbox.x, b.bbox.y, b.bbox.width, b.bbox.height);
        const cv::Mat mask = labels(rect) == k;
        const cv::Mat grey = src(rect);
        const cv::Moments shape = cv::moments(mask, true);
        const Eigen::Vector2d axes = ellipseAxes(shape.mu20 / shape.m00, shape.mu02 / shape.m00, shape.mu11 / shape.m00);
        b.major = axes[0];
        b.minor = axes[1];
        cv::minMaxLoc(grey, nullptr, &b.peak, nullptr, nullptr, mask);
        b.saturated_pixels = cv::countNonZero((grey >= sat) & mask);
        r = classifyBlob(b, params, image.width, image.height);
        if (r != RejectReason::None) {
            out.rejected.add(r);
            continue;
        }
        if (static_cast<int>(out.blobs.size()) >= params.max_blobs) {
            out.status = DetectionStatus::TOO_MANY_BLOBS;
            break;
        }
        const double bg = params.weighting == CentroidWeighting::Threshold
                              ? est.threshold
                              : localBackground(image, b.bbox, params.background_ring, est.threshold);
        cv::Mat weights;
        grey.convertTo(weights, CV_64F, 1.0, -bg);
        weights.setTo(0.0, ~mask);
        const cv::Moments m = cv::moments(weights, false);
        b.centre = {b.bbox.x + m.m10 / m.m00, b.bbox.y + m.m01 / m.m00};
        b.sum_intensity = m.m00;
        b.background = bg;
        out.blobs.push_back(b);
    }
    finishResult(out);
    return out;
}

void setOpenCvThreads(int threads) { cv::setNumThreads(threads); }

}  // namespace trident::detection
