// The rejection rules: too small, too large, elongated, saturated plateau, border.
#include <gtest/gtest.h>

#include "synthetic.hpp"
#include "trident/detection/detector.hpp"

using namespace trident;
using namespace trident::detection;
using namespace trident::detection::test;

namespace {

// A reference LED at (40, 40) plus `other` in a 160 x 120 frame with read noise.
DetectionResult withLed(const Spot& other, const DetectionParams& params = {}) {
    Canvas c(160, 120, 10.0);
    c.add({40.3, 40.6, 5.0, 0.8, 240.0});
    c.add(other);
    return detect(c.toImage(PixelFormat::Mono8, 2.0, 17), params);
}

}  // namespace

TEST(DetectorRejection, TooSmall) {
    const DetectionResult r = withLed({110.5, 60.2, 0.8, 0.6, 70.0});
    ASSERT_EQ(r.blobs.size(), 1u) << r.message;
    EXPECT_EQ(r.rejected.too_small, 1);
    EXPECT_EQ(r.rejected.total(), 1);
    EXPECT_NE(r.message.find("1 too small"), std::string::npos) << r.message;
}

TEST(DetectorRejection, TooLarge) {
    const DetectionResult r = withLed({110.5, 60.2, 15.0, 0.8, 240.0});
    ASSERT_EQ(r.blobs.size(), 1u) << r.message;
    EXPECT_EQ(r.rejected.too_large, 1);
    EXPECT_EQ(r.rejected.total(), 1);
}

TEST(DetectorRejection, ElongatedStreak) {
    const DetectionResult r = withLed({110.5, 60.2, 2.0, 0.8, 220.0, 30.0, 0.4});
    ASSERT_EQ(r.blobs.size(), 1u) << r.message;
    EXPECT_EQ(r.rejected.elongated, 1);
    EXPECT_EQ(r.rejected.total(), 1);
}

TEST(DetectorRejection, SaturatedPlateauOnlyWhenConfigured) {
    const Spot plateau{110.4, 60.7, 6.0, 0.8, 600.0};  // clipped at 255 over ~100 px
    const DetectionResult kept = withLed(plateau);
    ASSERT_EQ(kept.blobs.size(), 2u) << kept.message;
    const Blob& b = kept.blobs[1];
    EXPECT_GT(b.saturated_pixels, 50);
    EXPECT_EQ(b.peak, 255.0);
    EXPECT_LT((b.centre - Eigen::Vector2d(plateau.x, plateau.y)).norm(), 0.05);  // still symmetric
    EXPECT_EQ(kept.blobs[0].saturated_pixels, 0);

    DetectionParams p;
    p.reject_saturated_plateaus = true;
    p.max_saturated_pixels = 12;
    const DetectionResult rejected = withLed(plateau, p);
    ASSERT_EQ(rejected.blobs.size(), 1u) << rejected.message;
    EXPECT_EQ(rejected.rejected.saturated_plateau, 1);
}

TEST(DetectorRejection, BlobCutByTheBorder) {
    const DetectionResult r = withLed({2.5, 80.0, 5.0, 0.8, 240.0});
    ASSERT_EQ(r.blobs.size(), 1u) << r.message;
    EXPECT_EQ(r.rejected.border, 1);
}

TEST(DetectorRejection, DiscShapeIsRoundWithItsThresholdedDiameter) {
    Canvas c(64, 64, 10.0);
    c.add({31.6, 32.3, 6.0, 0.8, 240.0});
    DetectionParams p;
    p.threshold_mode = ThresholdMode::Absolute;
    p.threshold = 125.0;  // half the amplitude: the thresholded region is the disc itself
    const DetectionResult r = detect(c.toImage(PixelFormat::Mono8), p);
    ASSERT_EQ(r.blobs.size(), 1u) << r.message;
    const Blob& b = r.blobs[0];
    EXPECT_NEAR(b.major, 12.0, 0.6);
    EXPECT_NEAR(b.minor, 12.0, 0.6);
    EXPECT_LT(b.major / b.minor, 1.05);
    EXPECT_NEAR(b.area, 3.14159 * 36, 6.0);
    EXPECT_GT(b.sum_intensity, 0.5 * b.area * (b.peak - 125.0));  // sum of I - 125 over the blob
    EXPECT_LE(b.sum_intensity, b.area * (b.peak - 125.0));
    EXPECT_EQ(b.background, 125.0);
}

TEST(DetectorRejection, ParamsAreValidated) {
    DetectionParams p;
    p.min_area = 50;
    p.max_area = 10;
    EXPECT_NE(p.validate().find("max_area"), std::string::npos);
    Image im;
    im.width = im.height = 8;
    im.bytes.assign(64, 10);
    const DetectionResult r = detect(im, p);
    EXPECT_EQ(r.status, DetectionStatus::BAD_PARAMS);
    EXPECT_NE(r.message.find("max_area"), std::string::npos);
    EXPECT_TRUE(DetectionParams{}.validate().empty());
}
