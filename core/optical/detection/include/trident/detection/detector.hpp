#pragma once
// LED marker detection (paper 2.1.2): threshold, 8-connected region growing from every bright seed,
// grey centroid with the background subtracted. Full-frame scan, ROI windows around predicted
// centres, and the tracked mode that falls back to the full scan when a prediction is lost.
#include <Eigen/Core>
#include <memory>
#include <span>

#include "trident/detection/result.hpp"

namespace trident::detection {

namespace detail {
struct DetectorWorkspace;
}

// Holds the reusable buffers (visited marks with a generation counter, growth stack, samples), so
// that steady-state detection does not allocate. Mono8 and Mono16 share one templated code path.
// The full scan tests 256-byte blocks against the threshold with SSE2 (one max-reduction and compare)
// and descends to pixels only where a block holds a bright pixel; its cost is close to reading the
// frame once. Not thread-safe: use one Detector per camera / thread.
class Detector {
public:
    explicit Detector(DetectionParams params = {});
    ~Detector();
    Detector(Detector&&) noexcept;
    Detector& operator=(Detector&&) noexcept;

    const DetectionParams& params() const { return params_; }
    void setParams(const DetectionParams& params) { params_ = params; }

    // Whole frame. Auto threshold from a grid sample of the frame.
    DetectionResult detect(const Image& image);
    void detect(const Image& image, DetectionResult& out);  // reuses out's capacity

    // Seeds only inside square windows of half-size search_radius around the predictions; a blob
    // seeded there grows to its full extent, so its centre equals the full scan's. Auto threshold from
    // the windows' border pixels. full_scan = false; prediction_match / lost filled.
    DetectionResult detectRoi(const Image& image, std::span<const Eigen::Vector2d> predictions);
    void detectRoi(const Image& image, std::span<const Eigen::Vector2d> predictions, DetectionResult& out);

    // detectRoi; when any prediction is lost or the status is not OK (or there are no predictions),
    // a full scan instead (full_scan = true), with the predictions matched against its blobs.
    DetectionResult detectTracked(const Image& image, std::span<const Eigen::Vector2d> predictions);
    void detectTracked(const Image& image, std::span<const Eigen::Vector2d> predictions, DetectionResult& out);

private:
    DetectionParams params_;
    std::unique_ptr<detail::DetectorWorkspace> ws_;
};

// One-shot conveniences (a temporary Detector: they allocate).
DetectionResult detect(const Image& image, const DetectionParams& params);
DetectionResult detectRoi(const Image& image, std::span<const Eigen::Vector2d> predictions,
                          const DetectionParams& params);
DetectionResult detectTracked(const Image& image, std::span<const Eigen::Vector2d> predictions,
                              const DetectionParams& params);

// Fills result.prediction_match / result.lost: nearest blob within `radius` of each prediction.
void matchPredictions(std::span<const Eigen::Vector2d> predictions, double radius, DetectionResult& result);

}  // namespace trident::detection
