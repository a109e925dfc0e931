#include "trident/detection/background.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace trident::detection {
namespace {

std::uint16_t pixelAt(const Image& image, std::size_t i) {
    if (image.format == PixelFormat::Mono8) return image.bytes[i];
    std::uint16_t v;
    std::memcpy(&v, image.bytes.data() + 2 * i, 2);
    return v;
}

template <class P>
double ringMean(const P* img, int w, int h, const BBox& b, int ring, double threshold) {
    const int x0 = std::max(b.x - ring, 0), y0 = std::max(b.y - ring, 0);
    const int x1 = std::min(b.x + b.width - 1 + ring, w - 1), y1 = std::min(b.y + b.height - 1 + ring, h - 1);
    std::int64_t sum = 0, count = 0;
    auto take = [&](int x, int y) {
        const unsigned v = img[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)];
        if (v <= threshold) {
            sum += v;
            ++count;
        }
    };
    for (int x = x0; x <= x1; ++x) take(x, y0);
    if (y1 > y0)
        for (int x = x0; x <= x1; ++x) take(x, y1);
    for (int y = y0 + 1; y < y1; ++y) {
        take(x0, y);
        if (x1 > x0) take(x1, y);
    }
    return count > 0 ? static_cast<double>(sum) / static_cast<double>(count) : threshold;
}

}  // namespace

void sampleGrid(const Image& image, std::vector<std::uint16_t>& samples) {
    samples.clear();
    if (image.empty()) return;
    const int sx = std::max(1, image.width / 64), sy = std::max(1, image.height / 32);
    for (int y = sy / 2; y < image.height; y += sy)
        for (int x = sx / 2; x < image.width; x += sx)
            samples.push_back(pixelAt(image, static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) +
                                                 static_cast<std::size_t>(x)));
}

namespace {

// Exact sums of d = v - pivot over the samples in a clip window (integers: order does not matter).
struct Sums {
    std::int64_t n = 0, s1 = 0, s2 = 0;
};

// Level and sigma from the median and the 15.9 % quantile (robust to bright objects), refined by
// 3-sigma-clipped mean / std rounds until the clipped set of integer values [lo, hi] stops changing.
// `sums(lo, hi, pivot)` accumulates the samples in [lo, hi].
template <class SumsFn>
void clippedStats(double median, double p16, SumsFn&& sums, double& level, double& sigma) {
    double mean = median, sd = std::max(median - p16, 1.0);
    std::int64_t prev_lo = -1, prev_hi = -1;
    for (int round = 0; round < 8; ++round) {
        const double half = std::max(3.0 * sd, 1.0);
        const auto lo = static_cast<std::int64_t>(std::max(std::ceil(mean - half), 0.0));
        const auto hi = static_cast<std::int64_t>(std::min(std::floor(mean + half), 65535.0));
        if (lo == prev_lo && hi == prev_hi) break;
        prev_lo = lo;
        prev_hi = hi;
        const auto pivot = static_cast<std::int64_t>(std::llround(mean));
        const Sums s = sums(lo, hi, pivot);
        if (s.n < 2) break;
        const double n = static_cast<double>(s.n), dm = static_cast<double>(s.s1) / n;
        mean = static_cast<double>(pivot) + dm;
        sd = std::sqrt(std::max(static_cast<double>(s.s2) / n - dm * dm, 0.0)) / 0.9866;  // 3-sigma-clipped normal
    }
    level = mean;
    sigma = sd;
}

}  // namespace

BackgroundEstimate estimateFromSamples(std::span<std::uint16_t> s, const DetectionParams& params,
                                       PixelFormat format) {
    BackgroundEstimate e;
    e.samples = static_cast<int>(s.size());
    if (s.empty()) {
        e.threshold = params.threshold_mode == ThresholdMode::Absolute ? params.threshold : params.auto_min_contrast;
        return e;
    }
    const double sat = saturationLevel(params, format);
    const std::size_t n = s.size(), mid = n / 2, lo = static_cast<std::size_t>(static_cast<double>(n) * 0.1587);
    std::int64_t bright = 0, saturated = 0;
    const auto threshold = [&] {
        e.threshold = params.threshold_mode == ThresholdMode::Absolute
                          ? params.threshold
                          : e.level + std::max(params.auto_k * e.sigma, params.auto_min_contrast);
    };
    if (format == PixelFormat::Mono8) {
        // Histogram: the same order statistics and clipped sums, without touching the samples again.
        std::int64_t hist[256] = {};
        for (const std::uint16_t v : s) ++hist[std::min<std::uint16_t>(v, 255)];
        const auto quantile = [&](std::size_t k) {
            std::size_t acc = 0;
            for (int v = 0; v < 256; ++v)
                if ((acc += static_cast<std::size_t>(hist[v])) > k) return static_cast<double>(v);
            return 255.0;
        };
        clippedStats(
            quantile(mid), quantile(lo),
            [&](std::int64_t a, std::int64_t b, std::int64_t pivot) {
                Sums r;
                for (std::int64_t v = a; v <= std::min<std::int64_t>(b, 255); ++v) {
                    const std::int64_t d = v - pivot;
                    r.n += hist[v];
                    r.s1 += hist[v] * d;
                    r.s2 += hist[v] * d * d;
                }
                return r;
            },
            e.level, e.sigma);
        threshold();
        for (int v = 0; v < 256; ++v) {
            bright += v > e.threshold ? hist[v] : 0;
            saturated += v >= sat ? hist[v] : 0;
        }
    } else {
        const auto mid_it = s.begin() + static_cast<std::ptrdiff_t>(mid);
        std::nth_element(s.begin(), mid_it, s.end());
        const double median = *mid_it;
        const auto lo_it = s.begin() + static_cast<std::ptrdiff_t>(lo);
        std::nth_element(s.begin(), lo_it, mid_it);
        clippedStats(
            median, *lo_it,
            [&](std::int64_t a, std::int64_t b, std::int64_t pivot) {
                Sums r;  // branch-free: the clip edges are unpredictable
                for (const std::uint16_t v : s) {
                    const std::int64_t in = v >= a && v <= b, d = in * (v - pivot);
                    r.n += in;
                    r.s1 += d;
                    r.s2 += d * d;
                }
                return r;
            },
            e.level, e.sigma);
        threshold();
        for (const std::uint16_t v : s) {
            bright += v > e.threshold;
            saturated += v >= sat;
        }
    }
    e.bright_fraction = static_cast<double>(bright) / static_cast<double>(n);
    e.saturated_fraction = static_cast<double>(saturated) / static_cast<double>(n);
    const double max_background = params.max_background > 0.0 ? params.max_background : 0.5 * sat;
    e.saturated = e.bright_fraction > params.max_bright_fraction ||
                  e.saturated_fraction > params.max_bright_fraction || e.level > max_background;
    return e;
}

BackgroundEstimate estimateBackground(const Image& image, const DetectionParams& params) {
    std::vector<std::uint16_t> samples;
    sampleGrid(image, samples);
    return estimateFromSamples(samples, params, image.format);
}

double localBackground(const Image& image, const BBox& bbox, int ring, double threshold) {
    if (image.format == PixelFormat::Mono8)
        return ringMean(image.bytes.data(), image.width, image.height, bbox, ring, threshold);
    return ringMean(reinterpret_cast<const std::uint16_t*>(image.bytes.data()), image.width, image.height, bbox,
                    ring, threshold);
}

}  // namespace trident::detection
