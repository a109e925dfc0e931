// Bad and hostile input: empty or inconsistent images, sunlight, hundreds of blobs, nothing at all.
#include <gtest/gtest.h>

#include "synthetic.hpp"
#include "trident/detection/detector.hpp"
#include "trident/detection/opencv_baseline.hpp"

using namespace trident;
using namespace trident::detection;
using namespace trident::detection::test;

namespace {

Image uniform(int w, int h, std::uint8_t v) {
    Image im;
    im.width = w;
    im.height = h;
    im.bytes.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), v);
    return im;
}

DetectionParams absolute(double t) {
    DetectionParams p;
    p.threshold_mode = ThresholdMode::Absolute;
    p.threshold = t;
    return p;
}

// `n` LED-like discs (diameter 6 px) on a grid over the full frame.
Image manyBlobs(int n) {
    Canvas c(2048, 1088, 10.0);
    const DiscProfile profile(3.0, 0.8);
    for (int i = 0; i < n; ++i) c.add({30.0 + (i % 34) * 59.7, 30.0 + (i / 34) * 59.3, 3.0, 0.8, 230.0}, profile, 4);
    return c.toImage(PixelFormat::Mono8, 2.0, 5);
}

}  // namespace

TEST(DetectorBadInput, EmptyImage) {
    for (const DetectionResult& r : {detect(Image{}, {}), detectOpenCV(Image{}, {})}) {
        EXPECT_EQ(r.status, DetectionStatus::BAD_IMAGE);
        EXPECT_NE(r.message.find("empty"), std::string::npos) << r.message;
        EXPECT_TRUE(r.blobs.empty());
    }
}

TEST(DetectorBadInput, ByteCountNotMatchingTheDeclaredSize) {
    Image im = uniform(64, 48, 10);
    im.bytes.pop_back();
    EXPECT_EQ(detect(im, {}).status, DetectionStatus::BAD_IMAGE);
    im = uniform(64, 48, 10);
    im.format = PixelFormat::Mono16;  // needs twice the bytes
    const DetectionResult r = detect(im, {});
    EXPECT_EQ(r.status, DetectionStatus::BAD_IMAGE);
    EXPECT_NE(r.message.find("6144"), std::string::npos) << r.message;
    EXPECT_EQ(detectOpenCV(im, {}).status, DetectionStatus::BAD_IMAGE);
    const std::vector<Eigen::Vector2d> pred{{10, 10}};
    const DetectionResult t = detectTracked(im, pred, {});
    EXPECT_EQ(t.status, DetectionStatus::BAD_IMAGE);
    EXPECT_EQ(t.lost, std::vector<int>{0});
}

TEST(DetectorBadInput, AllPixelsSaturated) {
    const Image im = uniform(2048, 1088, 255);
    for (const DetectionParams& p : {DetectionParams{}, absolute(40.0)}) {
        const DetectionResult r = detect(im, p);
        EXPECT_EQ(r.status, DetectionStatus::SATURATED) << r.message;
        EXPECT_TRUE(r.blobs.empty());
        EXPECT_NE(r.message.find("saturated"), std::string::npos) << r.message;
        EXPECT_EQ(detectOpenCV(im, p).status, DetectionStatus::SATURATED);
    }
    Image im16 = scaleTo16(im);
    EXPECT_EQ(detect(im16, {}).status, DetectionStatus::SATURATED);
}

TEST(DetectorBadInput, BrightGlareOverMostOfTheFrame) {
    Canvas c(2048, 1088, 10.0);
    c.fill(0, 0, 1500, 1087, 180.0);  // unsaturated glare over 73 % of the frame
    c.add({1800.0, 500.0, 5.0, 0.8, 240.0});
    const Image im = c.toImage(PixelFormat::Mono8, 2.0, 1);
    EXPECT_EQ(detect(im, absolute(40.0)).status, DetectionStatus::SATURATED);
    EXPECT_EQ(detect(im, {}).status, DetectionStatus::SATURATED);  // background level too bright
}

TEST(DetectorBadInput, BrightAreaMissedByTheSamplesStopsTheGrowth) {
    // Rows 18..49 lie between the sample rows (17, 51): only the growth budget catches them.
    Canvas c(2048, 1088, 10.0);
    c.fill(0, 18, 2047, 49, 200.0);
    DetectionParams p = absolute(40.0);
    p.max_bright_fraction = 0.02;  // 44 564 px < 65 536 px bright
    const DetectionResult r = detect(c.toImage(PixelFormat::Mono8), p);
    EXPECT_EQ(r.status, DetectionStatus::SATURATED) << r.message;
    EXPECT_TRUE(r.blobs.empty());
    EXPECT_EQ(detectOpenCV(c.toImage(PixelFormat::Mono8), p).status, DetectionStatus::SATURATED);
}

TEST(DetectorBadInput, HundredsOfBlobsAreCappedAtMaxBlobs) {
    const Image im = manyBlobs(500);
    DetectionParams p;
    p.max_blobs = 100;
    const DetectionResult r = detect(im, p);
    EXPECT_EQ(r.status, DetectionStatus::TOO_MANY_BLOBS) << r.message;
    EXPECT_EQ(r.blobs.size(), 100u);  // the first 100 in raster order; the scan stopped there
    EXPECT_NE(r.message.find("too many"), std::string::npos);
    const DetectionResult cv = detectOpenCV(im, p);
    EXPECT_EQ(cv.status, DetectionStatus::TOO_MANY_BLOBS);
    EXPECT_EQ(cv.blobs.size(), 100u);
    p.max_blobs = 500;
    EXPECT_EQ(detect(im, p).status, DetectionStatus::OK);
    EXPECT_EQ(detect(im, p).blobs.size(), 500u);
}

TEST(DetectorBadInput, FrameWithoutBlobs) {
    const Image im = Canvas(2048, 1088, 10.0).toImage(PixelFormat::Mono8, 2.0, 8);
    const DetectionResult r = detect(im, {});
    EXPECT_EQ(r.status, DetectionStatus::NO_BLOBS) << r.message;
    EXPECT_TRUE(r.blobs.empty());
    EXPECT_EQ(r.rejected.total(), 0);  // 8 sigma: no noise pixel above threshold
    EXPECT_NE(r.message.find("no blobs"), std::string::npos);
    EXPECT_EQ(detectOpenCV(im, {}).status, DetectionStatus::NO_BLOBS);
    // Nothing but a uniform frame (no noise): the threshold stays auto_min_contrast above it.
    const DetectionResult flat = detect(uniform(640, 480, 10), {});
    EXPECT_EQ(flat.status, DetectionStatus::NO_BLOBS);
    EXPECT_DOUBLE_EQ(flat.threshold, 18.0);
}
