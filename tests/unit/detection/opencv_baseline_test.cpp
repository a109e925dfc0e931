// The hand-written detector against the OpenCV baseline: the same blob set.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "synthetic.hpp"
#include "trident/detection/detector.hpp"
#include "trident/detection/opencv_baseline.hpp"

using namespace trident;
using namespace trident::detection;
using namespace trident::detection::test;

namespace {

void expectSameBlobs(const DetectionResult& a, const DetectionResult& b) {
    EXPECT_EQ(a.status, b.status) << a.message << " / " << b.message;
    EXPECT_EQ(a.threshold, b.threshold);
    EXPECT_EQ(a.rejected.too_small, b.rejected.too_small);
    EXPECT_EQ(a.rejected.too_large, b.rejected.too_large);
    EXPECT_EQ(a.rejected.border, b.rejected.border);
    EXPECT_EQ(a.rejected.elongated, b.rejected.elongated);
    EXPECT_EQ(a.rejected.saturated_plateau, b.rejected.saturated_plateau);
    ASSERT_EQ(a.blobs.size(), b.blobs.size());
    for (const Blob& x : a.blobs) {
        const Blob* y = nullptr;
        for (const Blob& c : b.blobs)
            if (!y || (c.centre - x.centre).norm() < (y->centre - x.centre).norm()) y = &c;
        EXPECT_LT((x.centre - y->centre).norm(), 1e-6);
        EXPECT_EQ(x.area, y->area);
        EXPECT_EQ(x.peak, y->peak);
        EXPECT_EQ(x.saturated_pixels, y->saturated_pixels);
        EXPECT_EQ(x.bbox.x, y->bbox.x);
        EXPECT_EQ(x.bbox.y, y->bbox.y);
        EXPECT_EQ(x.bbox.width, y->bbox.width);
        EXPECT_EQ(x.bbox.height, y->bbox.height);
        EXPECT_NEAR(x.major, y->major, 1e-9);
        EXPECT_NEAR(x.minor, y->minor, 1e-9);
        EXPECT_NEAR(x.sum_intensity, y->sum_intensity, 1e-6 * x.sum_intensity);
        EXPECT_EQ(x.background, y->background);
    }
}

Canvas busyScene() {
    Canvas c = renderScene(standardScene());
    c.add({100.5, 600.5, 15.0, 0.8, 240.0});        // too large
    c.add({1900.2, 900.7, 6.0, 0.8, 600.0});        // saturated plateau
    c.add({2045.0, 500.0, 5.0, 0.8, 240.0});        // at the border
    c.fill(1600, 600, 1750, 1000, 120.0);           // a hand
    return c;
}

}  // namespace

TEST(OpenCvBaseline, SameBlobSetAsTheDetectorMono8) {
    const Image im = busyScene().toImage(PixelFormat::Mono8, 2.0, 31);
    for (const CentroidWeighting w : {CentroidWeighting::Threshold, CentroidWeighting::LocalBackground})
        for (const bool reject_saturated : {false, true}) {
            DetectionParams p;
            p.weighting = w;
            p.reject_saturated_plateaus = reject_saturated;
            const DetectionResult mine = detect(im, p), theirs = detectOpenCV(im, p);
            EXPECT_TRUE(mine.ok()) << mine.message;
            EXPECT_GE(mine.rejected.total(), 4) << mine.message;
            expectSameBlobs(mine, theirs);
        }
}

TEST(OpenCvBaseline, SameBlobSetAsTheDetectorMono16) {
    const Image im = busyScene().toImage(PixelFormat::Mono16, 2.0 * 257, 32, 257.0);
    for (const CentroidWeighting w : {CentroidWeighting::Threshold, CentroidWeighting::LocalBackground}) {
        DetectionParams p;
        p.weighting = w;
        p.auto_min_contrast = 8.0 * 257;
        const DetectionResult mine = detect(im, p), theirs = detectOpenCV(im, p);
        EXPECT_TRUE(mine.ok()) << mine.message;
        expectSameBlobs(mine, theirs);
    }
}

TEST(OpenCvBaseline, SameBlobSetWithAnAbsoluteThreshold) {
    const Image im = busyScene().toImage(PixelFormat::Mono8, 2.0, 33);
    DetectionParams p;
    p.threshold_mode = ThresholdMode::Absolute;
    p.threshold = 33.5;
    expectSameBlobs(detect(im, p), detectOpenCV(im, p));
}

TEST(OpenCvBaseline, RandomFramesOfOddSizesIncludingBlobsOnTheEdges) {
    // Sizes that are not multiples of the 64-byte scan block exercise the scalar tail; spots anywhere
    // (also cut by the edges) exercise the region growing at the image borders.
    std::mt19937_64 rng(2024);
    const int sizes[][2] = {{101, 77}, {333, 61}, {64, 64}, {1, 50}, {50, 1}, {257, 129}};
    int accepted = 0, rejected = 0;
    for (const auto& [w, h] : sizes)
        for (int trial = 0; trial < 4; ++trial) {
            Canvas c(w, h, 10.0);
            std::uniform_real_distribution<double> ux(-3.0, w + 2.0), uy(-3.0, h + 2.0), up(40, 300);
            std::uniform_int_distribution<int> ur(0, 4);
            const double radii[] = {0.7, 1.5, 3.0, 4.5, 6.0};  // few sizes: profiles are cached
            for (int k = 0; k < 12; ++k) c.add({ux(rng), uy(rng), radii[ur(rng)], 0.8, up(rng)}, 3);
            for (const PixelFormat f : {PixelFormat::Mono8, PixelFormat::Mono16}) {
                const Image im = f == PixelFormat::Mono8 ? c.toImage(f, 2.0, rng()) : c.toImage(f, 514.0, rng(), 257.0);
                DetectionParams p;
                p.threshold_mode = ThresholdMode::Absolute;
                p.threshold = f == PixelFormat::Mono8 ? 30.0 : 30.0 * 257;
                p.min_area = 3;
                p.max_bright_fraction = 1.0;
                p.max_background = f == PixelFormat::Mono8 ? 255.0 : 65535.0;
                SCOPED_TRACE(::testing::Message() << w << " x " << h << " trial " << trial);
                const DetectionResult mine = detect(im, p), theirs = detectOpenCV(im, p);
                expectSameBlobs(mine, theirs);
                accepted += static_cast<int>(mine.blobs.size());
                rejected += mine.rejected.total();
            }
        }
    std::printf("random frames: %d blobs accepted, %d rejected, identical in both\n", accepted, rejected);
    EXPECT_GT(accepted, 40);
    EXPECT_GT(rejected, 40);
}
