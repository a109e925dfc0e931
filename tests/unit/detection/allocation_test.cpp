// Steady-state detection does not touch the heap: a reused Detector and DetectionResult.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "synthetic.hpp"
#include "trident/detection/detector.hpp"

namespace {
bool g_counting = false;
long g_allocations = 0;
}  // namespace

// Counting replacements of the global allocation functions (this test binary only). GCC pairs the inlined
// malloc/free of these replacements with the new/delete expressions that call them and warns of a mismatch
// that does not exist: every new and delete of this binary goes through this one malloc/free pair.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
    if (g_counting) ++g_allocations;
    if (void* p = std::malloc(size ? size : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace trident;
using namespace trident::detection;
using namespace trident::detection::test;

TEST(DetectorAllocation, NoHeapAllocationPerFrameOnceWarm) {
    const Scene scene = standardScene();
    const Canvas canvas = renderScene(scene);
    const Image a = canvas.toImage(PixelFormat::Mono8, 2.0, 1), b = canvas.toImage(PixelFormat::Mono8, 2.0, 2);
    const Image a16 = scaleTo16(a), b16 = scaleTo16(b);
    std::vector<Eigen::Vector2d> good, lost;
    for (const Spot& s : scene.leds) good.emplace_back(s.x + 1.0, s.y - 1.0);
    lost = good;
    lost[0] += Eigen::Vector2d(80.0, 0.0);  // forces the tracked mode's fallback
    for (const bool mono16 : {false, true}) {
        DetectionParams p;
        if (mono16) p.auto_min_contrast *= 257;
        Detector d(p);
        DetectionResult r;
        const Image& x = mono16 ? a16 : a;
        const Image& y = mono16 ? b16 : b;
        const auto frame = [&] {
            d.detect(x, r);
            d.detect(y, r);
            d.detectRoi(x, good, r);
            d.detectTracked(y, good, r);
            d.detectTracked(x, lost, r);
        };
        frame();  // warm-up: buffers grow to their steady size
        g_allocations = 0;
        g_counting = true;
        for (int i = 0; i < 5; ++i) frame();
        g_counting = false;
        EXPECT_EQ(g_allocations, 0) << (mono16 ? "Mono16" : "Mono8");
        g_counting = true;  // the counter does see the library's allocations: a fresh result allocates
        { const DetectionResult fresh = d.detect(x); }
        g_counting = false;
        EXPECT_GT(g_allocations, 0);
        EXPECT_TRUE(r.full_scan);
        EXPECT_EQ(r.blobs.size(), 8u) << r.message;
    }
}
