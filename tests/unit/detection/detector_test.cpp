// Centre accuracy of the full-frame detector against analytic truth, Mono8 and Mono16.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "synthetic.hpp"
#include "trident/detection/detector.hpp"

using namespace trident;
using namespace trident::detection;
using namespace trident::detection::test;

namespace {

struct ErrorStats {
    double max = 0.0, sum2 = 0.0;
    int n = 0, missed = 0;
    double rms() const { return n ? std::sqrt(sum2 / n) : 0.0; }
};

// One disc at a random sub-pixel position in a small frame, `trials` times.
ErrorStats centreErrors(double radius, double peak, double noise, int trials, const DetectionParams& params,
                        std::uint64_t seed, PixelFormat format = PixelFormat::Mono8, double scale = 1.0) {
    const DiscProfile profile(radius, 0.8);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> offset(-0.5, 0.5);
    Detector detector(params);
    DetectionResult result;
    ErrorStats e;
    for (int t = 0; t < trials; ++t) {
        const Spot spot{32.0 + offset(rng), 32.0 + offset(rng), radius, 0.8, peak};
        Canvas canvas(64, 64, 10.0);
        canvas.add(spot, profile);
        detector.detect(canvas.toImage(format, noise, seed + static_cast<std::uint64_t>(t), scale), result);
        if (result.blobs.size() != 1) {
            ++e.missed;
            continue;
        }
        const double err = (result.blobs[0].centre - Eigen::Vector2d(spot.x, spot.y)).norm();
        e.max = std::max(e.max, err);
        e.sum2 += err * err;
        ++e.n;
    }
    return e;
}

}  // namespace

TEST(DetectorAccuracy, NoiselessCentresWithinTwoHundredthsOfAPixel) {
    for (const CentroidWeighting w : {CentroidWeighting::Threshold, CentroidWeighting::LocalBackground}) {
        DetectionParams p;
        p.weighting = w;
        for (const double r : {3.0, 5.0, 8.0}) {
            const ErrorStats e = centreErrors(r, 240.0, 0.0, 200, p, 11);
            std::printf("noiseless, %s, diameter %.0f px: max %.4f px, rms %.4f px\n",
                        w == CentroidWeighting::Threshold ? "threshold-weighted" : "local-background", 2 * r, e.max,
                        e.rms());
            EXPECT_EQ(e.missed, 0);
            EXPECT_LT(e.max, 0.02) << "diameter " << 2 * r;
        }
    }
}

TEST(DetectorAccuracy, ReadNoiseGivesSmallRmsError) {
    for (const CentroidWeighting w : {CentroidWeighting::Threshold, CentroidWeighting::LocalBackground}) {
        DetectionParams p;
        p.weighting = w;
        const ErrorStats e = centreErrors(5.0, 240.0, 2.0, 300, p, 23);
        std::printf("sigma 2 DN, %s, diameter 10 px, peak 240: rms %.4f px, max %.4f px\n",
                    w == CentroidWeighting::Threshold ? "threshold-weighted" : "local-background", e.rms(), e.max);
        EXPECT_EQ(e.missed, 0);
        EXPECT_LT(e.rms(), 0.05);
    }
}

TEST(DetectorAccuracy, Mono16NoiselessCentresAreAccurate) {
    DetectionParams p;
    p.auto_min_contrast = 8.0 * 257;
    const ErrorStats e = centreErrors(5.0, 240.0, 0.0, 100, p, 5, PixelFormat::Mono16, 257.0);
    std::printf("noiseless Mono16, diameter 10 px: max %.4f px\n", e.max);
    EXPECT_EQ(e.missed, 0);
    EXPECT_LT(e.max, 0.01);
}

TEST(DetectorAccuracy, Mono16GivesTheSameCentresAsTheMono8FrameScaled) {
    const Scene scene = standardScene();
    const Image im8 = renderScene(scene).toImage(PixelFormat::Mono8, 2.0, 7);
    const Image im16 = scaleTo16(im8, 257);
    for (const ThresholdMode mode : {ThresholdMode::Absolute, ThresholdMode::Auto}) {
        DetectionParams p8;
        p8.threshold_mode = mode;
        p8.threshold = 40.0;
        DetectionParams p16 = p8;
        p16.threshold = 40.0 * 257;
        p16.auto_min_contrast = p8.auto_min_contrast * 257;
        const DetectionResult r8 = detect(im8, p8), r16 = detect(im16, p16);
        ASSERT_TRUE(r8.ok()) << r8.message;
        ASSERT_EQ(r8.blobs.size(), r16.blobs.size());
        EXPECT_NEAR(r16.threshold, 257 * r8.threshold, 1e-6);
        for (std::size_t i = 0; i < r8.blobs.size(); ++i) {
            EXPECT_LT((r8.blobs[i].centre - r16.blobs[i].centre).norm(), 1e-9);
            EXPECT_EQ(r8.blobs[i].area, r16.blobs[i].area);
            EXPECT_NEAR(r8.blobs[i].peak * 257, r16.blobs[i].peak, 1e-9);
        }
    }
}

TEST(DetectorAccuracy, FindsTheSceneLedsWithTheirTrueCentres) {
    const Scene scene = standardScene();
    const Image im = renderScene(scene).toImage(PixelFormat::Mono8, 2.0, 3);
    const DetectionResult r = detect(im, DetectionParams{});
    ASSERT_TRUE(r.ok()) << r.message;
    std::printf("scene: %s; threshold %.2f DN, background %.2f DN, sigma %.2f DN\n", r.message.c_str(), r.threshold,
                r.background, r.noise_sigma);
    EXPECT_NEAR(r.background, 10.0, 0.3);
    EXPECT_NEAR(r.noise_sigma, 2.0, 0.3);
    // 7 LEDs + the dim round reflection (indistinguishable from a marker here); small one and streak rejected.
    EXPECT_EQ(r.blobs.size(), 8u);
    EXPECT_EQ(r.rejected.too_small, 1);
    EXPECT_EQ(r.rejected.elongated, 1);
    for (const Spot& led : scene.leds) {
        double best = 1e9;
        for (const Blob& b : r.blobs) best = std::min(best, (b.centre - Eigen::Vector2d(led.x, led.y)).norm());
        EXPECT_LT(best, 0.05) << "LED at " << led.x << ", " << led.y;
    }
    // Raster order of the first pixel.
    for (std::size_t i = 1; i < r.blobs.size(); ++i) EXPECT_LE(r.blobs[i - 1].bbox.y, r.blobs[i].bbox.y);
}

TEST(Detector, ReusedOverManyFramesIncludingTheGenerationWrap) {
    Canvas c(24, 24, 10.0);
    c.add({11.7, 12.2, 4.0, 0.8, 240.0});
    const Image im = c.toImage(PixelFormat::Mono8);
    Detector detector;
    DetectionResult r;
    int wrong = 0;
    for (int i = 0; i < 70000; ++i) {
        detector.detect(im, r);
        wrong += r.blobs.size() != 1 || (r.blobs[0].centre - Eigen::Vector2d(11.7, 12.2)).norm() > 0.02;
    }
    EXPECT_EQ(wrong, 0);
}
