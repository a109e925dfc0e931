#include "trident/detection/background.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <iterator>
#include <utility>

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
    if (image.empty() || image.bytes.size() < static_cast<std::size_t>(image.width) *
                                                  static_cast<std::size_t>(image.height) *
                                                  static_cast<std::size_t>(image.bytesPerPixel()))
        return;
    const int sx = std::max(1, image.width / 64), sy = std::max(1, image.height / 32);
    // Prefetch first: the sample rows then arrive in parallel instead of one miss after another.
    for (int y = sy / 2; y < image.height; y += sy)
        for (int x = sx / 2; x < image.width; x += std::max(sx, 64 / image.bytesPerPixel()))
            __builtin_prefetch(image.bytes.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) +
                                                     static_cast<std::size_t>(x)) *
                                                        static_cast<std::size_t>(image.bytesPerPixel()));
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

namespace {

// Sorts the samples: a counting sort when all are < 256, else a two-pass LSD radix sort that uses the
// vector's second half as scratch (the capacity is kept between frames).
void sortSamples(std::vector<std::uint16_t>& s) {
    const std::size_t n = s.size();
    std::uint16_t top = 0;
    for (const std::uint16_t v : s) top = std::max(top, v);
    std::size_t count[256];
    if (top < 256) {
        std::fill(std::begin(count), std::end(count), std::size_t{0});
        for (const std::uint16_t v : s) ++count[v];
        std::size_t k = 0;
        for (std::size_t v = 0; v < 256; ++v)
            for (std::size_t c = count[v]; c > 0; --c) s[k++] = static_cast<std::uint16_t>(v);
        return;
    }
    s.resize(2 * n);
    std::uint16_t *a = s.data(), *b = s.data() + n;
    for (const int shift : {0, 8}) {
        std::fill(std::begin(count), std::end(count), std::size_t{0});
        for (std::size_t i = 0; i < n; ++i) ++count[(a[i] >> shift) & 0xFFu];
        std::size_t offset = 0;
        for (std::size_t& c : count) offset += std::exchange(c, offset);
        for (std::size_t i = 0; i < n; ++i) b[count[(a[i] >> shift) & 0xFFu]++] = a[i];
        std::swap(a, b);
    }
    s.resize(n);  // two passes: the sorted data is back in the first half
}

}  // namespace

BackgroundEstimate estimateFromSamples(std::vector<std::uint16_t>& s, const DetectionParams& params,
                                       PixelFormat format) {
    BackgroundEstimate e;
    e.samples = static_cast<int>(s.size());
    if (s.empty()) {
        e.threshold = params.threshold_mode == ThresholdMode::Absolute ? params.threshold : params.auto_min_contrast;
        return e;
    }
    sortSamples(s);
    const std::size_t n = s.size();
    const auto index = [&](std::int64_t v) {  // first sample >= v
        return static_cast<std::size_t>(std::lower_bound(s.begin(), s.end(), v) - s.begin());
    };
    clippedStats(
        s[n / 2], s[static_cast<std::size_t>(static_cast<double>(n) * 0.1587)],
        [&](std::int64_t a, std::int64_t b, std::int64_t pivot) {
            Sums r;
            const std::size_t end = index(b + 1);
            for (std::size_t k = index(a); k < end; ++k) {
                const std::int64_t d = s[k] - pivot;
                ++r.n;
                r.s1 += d;
                r.s2 += d * d;
            }
            return r;
        },
        e.level, e.sigma);
    e.threshold = params.threshold_mode == ThresholdMode::Absolute
                      ? params.threshold
                      : e.level + std::max(params.auto_k * e.sigma, params.auto_min_contrast);
    const double sat = saturationLevel(params, format);
    const std::size_t above = n - index(static_cast<std::int64_t>(std::min(std::floor(e.threshold), 65536.0)) + 1);
    const std::size_t saturated = n - index(static_cast<std::int64_t>(std::min(std::ceil(sat), 65536.0)));
    e.bright_fraction = static_cast<double>(above) / static_cast<double>(n);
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
