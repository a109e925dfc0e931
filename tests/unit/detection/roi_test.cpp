// ROI mode around predicted centres, and the tracked mode's fallback to the full scan.
#include <gtest/gtest.h>

#include "synthetic.hpp"
#include "trident/detection/detector.hpp"

using namespace trident;
using namespace trident::detection;
using namespace trident::detection::test;

namespace {

struct Fixture {
    Scene scene = standardScene();
    Image image = renderScene(scene).toImage(PixelFormat::Mono8, 2.0, 99);
    // Predictions a few px off the true centres, as from a previous frame.
    std::vector<Eigen::Vector2d> predictions() const {
        std::vector<Eigen::Vector2d> p;
        for (std::size_t i = 0; i < scene.leds.size(); ++i)
            p.emplace_back(scene.leds[i].x + 3.0 * std::cos(i), scene.leds[i].y - 4.0 * std::sin(i));
        return p;
    }
};

// Rendered once for all tests.
const Fixture& fixture() {
    static const Fixture f;
    return f;
}

const Blob* nearest(const DetectionResult& r, const Eigen::Vector2d& c) {
    const Blob* best = nullptr;
    for (const Blob& b : r.blobs)
        if (!best || (b.centre - c).norm() < (best->centre - c).norm()) best = &b;
    return best;
}

DetectionParams absolute() {
    DetectionParams p;
    p.threshold_mode = ThresholdMode::Absolute;
    p.threshold = 40.0;
    return p;
}

}  // namespace

TEST(DetectorRoi, FindsTheSameCentresAsTheFullScan) {
    const Fixture& f = fixture();
    const auto pred = f.predictions();
    Detector d(absolute());
    const DetectionResult full = d.detect(f.image);
    const DetectionResult roi = d.detectRoi(f.image, pred);
    ASSERT_TRUE(roi.ok()) << roi.message;
    EXPECT_FALSE(roi.full_scan);
    EXPECT_TRUE(roi.lost.empty());
    ASSERT_EQ(roi.prediction_match.size(), pred.size());
    EXPECT_EQ(roi.blobs.size(), pred.size());
    for (std::size_t i = 0; i < pred.size(); ++i) {
        ASSERT_GE(roi.prediction_match[i], 0);
        const Blob& b = roi.blobs[static_cast<std::size_t>(roi.prediction_match[i])];
        const Blob* g = nearest(full, b.centre);
        ASSERT_NE(g, nullptr);
        EXPECT_LT((b.centre - g->centre).norm(), 1e-9);
        EXPECT_EQ(b.area, g->area);
        EXPECT_LT((b.centre - Eigen::Vector2d(f.scene.leds[i].x, f.scene.leds[i].y)).norm(), 0.05);
    }
}

TEST(DetectorRoi, AutoThresholdFromTheWindowsIsClose) {
    const Fixture& f = fixture();
    const auto pred = f.predictions();
    Detector d;
    const DetectionResult full = d.detect(f.image), roi = d.detectRoi(f.image, pred);
    ASSERT_TRUE(roi.ok() && roi.lost.empty()) << roi.message;
    EXPECT_NEAR(roi.threshold, full.threshold, 2.0);
    for (const Blob& b : roi.blobs) EXPECT_LT((b.centre - nearest(full, b.centre)->centre).norm(), 0.02);
}

TEST(DetectorRoi, ReportsLostPredictions) {
    const Fixture& f = fixture();
    auto pred = f.predictions();
    pred.emplace_back(1000.0, 700.0);   // nothing there
    pred.emplace_back(-100.0, -100.0);  // outside the image
    pred.emplace_back(std::nan(""), 5.0);
    const DetectionResult r = detectRoi(f.image, pred, absolute());
    EXPECT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(r.lost, (std::vector<int>{7, 8, 9}));
    EXPECT_EQ(r.prediction_match[7], -1);
    EXPECT_EQ(r.blobs.size(), 7u);
}

TEST(DetectorRoi, OverlappingWindowsDoNotDuplicateBlobs) {
    const Fixture& f = fixture();
    const Spot& led = f.scene.leds[2];
    const std::vector<Eigen::Vector2d> pred{{led.x + 2, led.y}, {led.x - 2, led.y + 1}};
    const DetectionResult r = detectRoi(f.image, pred, absolute());
    ASSERT_EQ(r.blobs.size(), 1u);
    EXPECT_EQ(r.prediction_match, (std::vector<int>{0, 0}));
}

TEST(DetectorTracked, StaysInRoiModeWhileAllPredictionsAreFound) {
    const Fixture& f = fixture();
    const DetectionResult r = detectTracked(f.image, f.predictions(), absolute());
    EXPECT_TRUE(r.ok());
    EXPECT_FALSE(r.full_scan);
    EXPECT_TRUE(r.lost.empty());
}

TEST(DetectorTracked, FallsBackToTheFullScanWhenAPredictionIsLost) {
    const Fixture& f = fixture();
    auto pred = f.predictions();
    pred[3] += Eigen::Vector2d(60.0, 0.0);  // the LED moved further than the search radius
    Detector d(absolute());
    const DetectionResult full = d.detect(f.image);
    const DetectionResult r = d.detectTracked(f.image, pred);
    EXPECT_TRUE(r.ok());
    EXPECT_TRUE(r.full_scan);
    EXPECT_EQ(r.blobs.size(), full.blobs.size());  // all LEDs and the spurious blob, for re-association
    EXPECT_EQ(r.lost, (std::vector<int>{3}));
    for (std::size_t i = 0; i < pred.size(); ++i)
        if (i != 3) {
            EXPECT_GE(r.prediction_match[i], 0);
        }
}

TEST(DetectorRoi, Mono16WindowsFindTheSameCentresAsTheFullScan) {
    const Fixture& f = fixture();
    const Image im16 = scaleTo16(f.image);
    DetectionParams p = absolute();
    p.threshold *= 257;
    Detector d(p);
    const DetectionResult full = d.detect(im16), roi = d.detectRoi(im16, f.predictions());
    ASSERT_TRUE(roi.ok() && roi.lost.empty()) << roi.message;
    EXPECT_EQ(roi.blobs.size(), 7u);
    for (const Blob& b : roi.blobs) EXPECT_LT((b.centre - nearest(full, b.centre)->centre).norm(), 1e-9);
}

TEST(DetectorRoi, LargeRadiusUsesTheVectorScanToo) {
    const Fixture& f = fixture();
    DetectionParams p = absolute();
    p.search_radius = 70.0;  // 141-px window rows: whole 64-byte blocks plus tails
    Detector d(p);
    const DetectionResult full = d.detect(f.image), roi = d.detectRoi(f.image, f.predictions());
    ASSERT_TRUE(roi.ok() && roi.lost.empty()) << roi.message;
    for (const Blob& b : roi.blobs) EXPECT_LT((b.centre - nearest(full, b.centre)->centre).norm(), 1e-9);
}
