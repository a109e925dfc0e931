// Detection speed on the standard scene (2048 x 1088, 7 LEDs + 3 spurious blobs, sigma 2 DN), per frame:
// the memory-bandwidth floor (summing all bytes), the full scan, the ROI mode around the 7 LEDs, and the
// OpenCV baseline. The argument is how many distinct frames (different noise) are cycled: 3 = one
// triplet, cache-resident after the first pass; 48 = 100+ MB, read from DRAM like frames fresh from
// the cameras.
#include <benchmark/benchmark.h>

#include <emmintrin.h>

#include <numeric>
#include <span>

#include "synthetic.hpp"
#include "trident/detection/detector.hpp"
#include "trident/detection/opencv_baseline.hpp"

using namespace trident;
using namespace trident::detection;
using namespace trident::detection::test;

namespace {

// The first `count` frames of a lazily grown pool per format.
std::span<const Image> frames(PixelFormat format, std::int64_t count) {
    static std::vector<Image> pool[2];
    static const Canvas canvas = renderScene(standardScene());
    auto& v = pool[format == PixelFormat::Mono8 ? 0 : 1];
    while (static_cast<std::int64_t>(v.size()) < count) {
        const auto seed = static_cast<std::uint64_t>(v.size() + 1);
        v.push_back(format == PixelFormat::Mono8 ? canvas.toImage(format, 2.0, seed)
                                                 : canvas.toImage(format, 2.0 * 257, seed, 257.0));
    }
    return std::span<const Image>(v.data(), static_cast<std::size_t>(count));
}

DetectionParams paramsFor(PixelFormat format) {
    DetectionParams p;
    if (format == PixelFormat::Mono16) p.auto_min_contrast *= 257;
    return p;
}

// Sum of all bytes with SSE2 psadbw: one pass at the memory / cache bandwidth.
std::uint64_t sumBytes(const std::vector<std::uint8_t>& b) {
    __m128i acc = _mm_setzero_si128();
    std::size_t i = 0;
    for (; i + 64 <= b.size(); i += 64) {
        const auto* q = reinterpret_cast<const __m128i*>(b.data() + i);
        const __m128i z = _mm_setzero_si128();
        acc = _mm_add_epi64(acc, _mm_add_epi64(_mm_sad_epu8(_mm_loadu_si128(q), z), _mm_sad_epu8(_mm_loadu_si128(q + 1), z)));
        acc = _mm_add_epi64(acc, _mm_add_epi64(_mm_sad_epu8(_mm_loadu_si128(q + 2), z), _mm_sad_epu8(_mm_loadu_si128(q + 3), z)));
    }
    std::uint64_t s = static_cast<std::uint64_t>(_mm_cvtsi128_si64(acc)) +
                      static_cast<std::uint64_t>(_mm_cvtsi128_si64(_mm_unpackhi_epi64(acc, acc)));
    for (; i < b.size(); ++i) s += b[i];
    return s;
}

void setCounters(benchmark::State& state, std::span<const Image> f) {
    state.SetItemsProcessed(state.iterations());  // frames
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * f[0].bytes.size()));
}

void BM_ScanFloor(benchmark::State& state, PixelFormat format) {
    const auto f = frames(format, state.range(0));
    std::size_t k = 0;
    for (auto _ : state) benchmark::DoNotOptimize(sumBytes(f[k++ % f.size()].bytes));
    setCounters(state, f);
}

void BM_ScanFloorAccumulate(benchmark::State& state) {  // the naive loop, for reference
    const auto f = frames(PixelFormat::Mono8, state.range(0));
    std::size_t k = 0;
    for (auto _ : state) {
        const auto& b = f[k++ % f.size()].bytes;
        benchmark::DoNotOptimize(std::accumulate(b.begin(), b.end(), std::uint64_t{0}));
    }
    setCounters(state, f);
}

void BM_DetectFull(benchmark::State& state, PixelFormat format) {
    const auto f = frames(format, state.range(0));
    Detector d(paramsFor(format));
    DetectionResult r;
    std::size_t k = 0;
    for (auto _ : state) {
        d.detect(f[k++ % f.size()], r);
        benchmark::DoNotOptimize(r.blobs.data());
    }
    if (r.blobs.size() != 8) state.SkipWithError(("unexpected result: " + r.message).c_str());
    setCounters(state, f);
}

void BM_DetectRoi(benchmark::State& state, PixelFormat format) {
    const auto f = frames(format, state.range(0));
    std::vector<Eigen::Vector2d> predictions;
    for (const Spot& s : standardScene().leds) predictions.emplace_back(s.x + 1.5, s.y - 2.0);
    Detector d(paramsFor(format));
    DetectionResult r;
    std::size_t k = 0;
    for (auto _ : state) {
        d.detectRoi(f[k++ % f.size()], predictions, r);
        benchmark::DoNotOptimize(r.blobs.data());
    }
    if (!r.lost.empty() || r.blobs.size() != 7) state.SkipWithError(("unexpected result: " + r.message).c_str());
    setCounters(state, f);
}

void BM_DetectOpenCV(benchmark::State& state, PixelFormat format) {
    const auto f = frames(format, state.range(0));
    const DetectionParams p = paramsFor(format);
    DetectionResult r;
    std::size_t k = 0;
    for (auto _ : state) {
        r = detectOpenCV(f[k++ % f.size()], p);
        benchmark::DoNotOptimize(r.blobs.data());
    }
    if (r.blobs.size() != 8) state.SkipWithError(("unexpected result: " + r.message).c_str());
    setCounters(state, f);
}

}  // namespace

BENCHMARK_CAPTURE(BM_ScanFloor, mono8, PixelFormat::Mono8)->Arg(3)->Arg(48);
BENCHMARK(BM_ScanFloorAccumulate)->Arg(3);
BENCHMARK_CAPTURE(BM_DetectFull, mono8, PixelFormat::Mono8)->Arg(3)->Arg(48);
BENCHMARK_CAPTURE(BM_DetectRoi, mono8, PixelFormat::Mono8)->Arg(3)->Arg(48);
BENCHMARK_CAPTURE(BM_DetectOpenCV, mono8, PixelFormat::Mono8)->Arg(3)->Arg(48);
BENCHMARK_CAPTURE(BM_ScanFloor, mono16, PixelFormat::Mono16)->Arg(3)->Arg(48);
BENCHMARK_CAPTURE(BM_DetectFull, mono16, PixelFormat::Mono16)->Arg(3)->Arg(48);
BENCHMARK_CAPTURE(BM_DetectRoi, mono16, PixelFormat::Mono16)->Arg(3);
BENCHMARK_CAPTURE(BM_DetectOpenCV, mono16, PixelFormat::Mono16)->Arg(3);

BENCHMARK_MAIN();
