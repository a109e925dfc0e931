#include "trident/detection/detector.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <initializer_list>

#include "trident/detection/background.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace trident::detection {

namespace detail {
// Reused between frames. `mark[i] == gen` means pixel i was already queued in this frame, so the
// frame-sized buffer is only written where pixels are bright (cleared once per 65535 frames).
struct DetectorWorkspace {
    std::vector<std::uint16_t> mark;
    std::uint16_t gen = 0;
    int w = 0, h = 0;
    std::vector<std::uint32_t> stack;     // packed x | y << 16
    std::vector<std::size_t> pending;     // bright pixels found by the scan, not yet grown
    std::vector<std::uint16_t> samples;   // background estimate

    void beginFrame(int width, int height) {
        if (width != w || height != h) {
            w = width;
            h = height;
            mark.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
            gen = 0;
        }
        if (++gen == 0) {
            std::fill(mark.begin(), mark.end(), std::uint16_t{0});
            gen = 1;
        }
    }
};
}  // namespace detail

namespace {

using detail::DetectorWorkspace;

#if defined(__SSE2__)
// Per pixel type: "above threshold" as a saturating subtraction (non-zero lane <=> v > t), the lanes'
// bit mask (pixel j <-> bit j << kShift), and the block pre-test constant (see forEachBright).
template <class P>
struct Simd;
template <>
struct Simd<std::uint8_t> {
    static constexpr std::size_t kLanes = 16;
    static constexpr int kShift = 0;
    static __m128i splat(unsigned t) { return _mm_set1_epi8(static_cast<char>(t)); }
    static __m128i above(__m128i v, __m128i t) { return _mm_subs_epu8(v, t); }
    static unsigned bits(__m128i a) {
        return ~static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(a, _mm_setzero_si128()))) & 0xFFFFu;
    }
    static __m128i pretest(unsigned t) { return splat(t); }  // exact for bytes
};
template <>
struct Simd<std::uint16_t> {
    static constexpr std::size_t kLanes = 8;
    static constexpr int kShift = 1;
    static __m128i splat(unsigned t) { return _mm_set1_epi16(static_cast<short>(t)); }
    static __m128i above(__m128i v, __m128i t) { return _mm_subs_epu16(v, t); }
    static unsigned bits(__m128i a) {
        return ~static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi16(a, _mm_setzero_si128()))) & 0x5555u;
    }
    // A lane v > t has a high byte >= t >> 8, and the bytewise maximum keeps the largest high byte
    // (little-endian: odd bytes): pass when some high byte > (t >> 8) - 1; low bytes never pass.
    // With t < 256 only all-zero blocks are skipped.
    static __m128i pretest(unsigned t) {
        const unsigned hb = t >> 8;
        return hb == 0 ? _mm_setzero_si128() : _mm_set1_epi16(static_cast<short>(((hb - 1) << 8) | 0xFFu));
    }
};

inline bool anySet(__m128i a) { return _mm_movemask_epi8(_mm_cmpeq_epi8(a, _mm_setzero_si128())) != 0xFFFF; }
#endif

// Calls on(i) for each i in [0, n) with p[i] > t, in increasing order, until on() returns false.
// Blocks of 256 bytes are reduced by a bytewise maximum and pre-tested once (exact for Mono8,
// conservative for Mono16); only a block that passes descends to 16-byte vectors and then to pixels.
template <class P, class F>
bool forEachBright(const P* p, std::size_t n, unsigned t, F&& on) {
    std::size_t i = 0;
#if defined(__SSE2__)
    using S = Simd<P>;
    constexpr std::size_t V = S::kLanes, kBlock = 16 * V;
    const __m128i tv = S::splat(t), pre = S::pretest(t);
    const auto load = [p](std::size_t k) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + k)); };
    const auto vector = [&](std::size_t k) {
        for (unsigned m = S::bits(S::above(load(k), tv)); m != 0; m &= m - 1)
            if (!on(k + (static_cast<std::size_t>(std::countr_zero(m)) >> S::kShift))) return false;
        return true;
    };
    for (; i + kBlock <= n; i += kBlock) {
        __m128i m[4];
        for (std::size_t k = 0; k < 4; ++k)
            m[k] = _mm_max_epu8(_mm_max_epu8(load(i + 4 * k * V), load(i + (4 * k + 1) * V)),
                                _mm_max_epu8(load(i + (4 * k + 2) * V), load(i + (4 * k + 3) * V)));
        if (!anySet(_mm_subs_epu8(_mm_max_epu8(_mm_max_epu8(m[0], m[1]), _mm_max_epu8(m[2], m[3])), pre))) continue;
        for (std::size_t k = 0; k < kBlock; k += V)
            if (!vector(i + k)) return false;
    }
    for (; i + V <= n; i += V)
        if (!vector(i)) return false;
#endif
    for (; i < n; ++i)
        if (p[i] > t && !on(i)) return false;
    return true;
}

// Sums over a region's pixels, coordinates relative to its seed: exact in 64-bit integers.
struct Moments {
    std::int64_t n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, sv = 0, svx = 0, svy = 0;
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    unsigned peak = 0;
    int saturated = 0;
};

struct Window {
    int x0, y0, x1, y1;  // inclusive
};

// The square window of half-size ceil(radius) around a prediction, clipped; false when outside.
bool windowFor(const Eigen::Vector2d& c, double radius, int w, int h, Window& win) {
    if (!std::isfinite(c.x()) || !std::isfinite(c.y())) return false;
    const double half = std::ceil(radius);
    const double x0 = std::max(std::round(c.x()) - half, 0.0), x1 = std::min(std::round(c.x()) + half, w - 1.0);
    const double y0 = std::max(std::round(c.y()) - half, 0.0), y1 = std::min(std::round(c.y()) + half, h - 1.0);
    if (x0 > x1 || y0 > y1) return false;
    win = {static_cast<int>(x0), static_cast<int>(y0), static_cast<int>(x1), static_cast<int>(y1)};
    return true;
}

// One detection pass over one frame, for pixel type P.
template <class P>
class Pass {
public:
    Pass(const Image& image, const DetectionParams& params, const BackgroundEstimate& est, DetectorWorkspace& ws,
         DetectionResult& out)
        : image_(image),
          img_(reinterpret_cast<const P*>(image.bytes.data())),
          w_(image.width),
          h_(image.height),
          params_(params),
          threshold_(est.threshold),
          ws_(ws),
          out_(out) {
        constexpr double max_value = sizeof(P) == 1 ? 255.0 : 65535.0;
        t_ = static_cast<unsigned>(std::min(std::floor(threshold_), max_value));
        sat_ = static_cast<unsigned>(std::min(std::ceil(saturationLevel(params, image.format)), max_value + 1.0));
        bright_limit_ = static_cast<std::size_t>(params.max_bright_fraction * static_cast<double>(w_) *
                                                 static_cast<double>(h_));
    }

    // The frame is scanned in chunks of kLagRows rows; the seeds found in one chunk are grown after
    // the next chunk is scanned, so that growth reads rows the scan has just brought into cache, and
    // their mark lines were prefetched when the scan found them (this matters for frames in DRAM).
    void fullScan() {
        if (nothingBright()) return;
        constexpr std::size_t kLagRows = 32;
        const std::size_t n = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
        const std::size_t chunk = kLagRows * static_cast<std::size_t>(w_);
        auto& pending = ws_.pending;
        pending.clear();
        for (std::size_t c0 = 0; c0 < n; c0 += chunk) {
            const std::size_t older = pending.size();
            forEachBright(img_ + c0, std::min(chunk, n - c0), t_, [&](std::size_t k) {
                __builtin_prefetch(ws_.mark.data() + c0 + k, 1);
                pending.push_back(c0 + k);
                return true;
            });
            if (!growPending(older)) return;
            pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(older));
        }
        growPending(pending.size());
    }

    void windows(std::span<const Eigen::Vector2d> predictions) {
        if (nothingBright()) return;
        const std::size_t W = static_cast<std::size_t>(w_);
        for (const Eigen::Vector2d& c : predictions) {
            Window win;
            if (!windowFor(c, params_.search_radius, w_, h_, win)) continue;
            for (int y = win.y0; y <= win.y1; ++y) {
                const std::size_t row = static_cast<std::size_t>(y) * W + static_cast<std::size_t>(win.x0);
                if (!forEachBright(img_ + row, static_cast<std::size_t>(win.x1 - win.x0 + 1), t_,
                                   [this, row](std::size_t k) {
                                       return ws_.mark[row + k] == ws_.gen || seed(row + k);
                                   }))
                    return;
            }
        }
    }

private:
    bool growPending(std::size_t count) {
        for (std::size_t k = 0; k < count; ++k) {
            const std::size_t i = ws_.pending[k];
            if (ws_.mark[i] != ws_.gen && !seed(i)) return false;  // most were claimed by a growth
        }
        return true;
    }

    bool nothingBright() const { return threshold_ >= (sizeof(P) == 1 ? 255.0 : 65535.0); }

    // An unclaimed bright pixel: grows its region and applies the rules. False stops the scan.
    bool seed(std::size_t i) {
        const int y = static_cast<int>(i / static_cast<std::size_t>(w_));
        const int x = static_cast<int>(i - static_cast<std::size_t>(y) * static_cast<std::size_t>(w_));
        Moments m;
        if (!grow(x, y, m)) {
            out_.status = DetectionStatus::SATURATED;
            char buf[128];
            std::snprintf(buf, sizeof buf, "image saturated: more than %.0f %% of the pixels above %.1f DN",
                          100.0 * params_.max_bright_fraction, threshold_);
            out_.message = buf;
            out_.blobs.clear();
            return false;
        }
        return accept(m, x, y);
    }

    bool bright(std::size_t i) const { return img_[i] > t_; }
    bool fresh(std::size_t i) const { return img_[i] > t_ && ws_.mark[i] != ws_.gen; }

    // 8-connected region growing from (sx, sy) over pixels > t, a row run at a time: claim the run
    // through the popped pixel, then queue one seed per bright unclaimed stretch of the rows above and
    // below (one pixel wider on each side). False when the bright-pixel budget is spent.
    bool grow(int sx, int sy, Moments& m) {
        const std::size_t W = static_cast<std::size_t>(w_);
        auto& stack = ws_.stack;
        stack.clear();
        stack.push_back(static_cast<std::uint32_t>(sx) | static_cast<std::uint32_t>(sy) << 16);
        m.x0 = m.x1 = sx;
        m.y0 = m.y1 = sy;
        while (!stack.empty()) {
            const std::uint32_t c = stack.back();
            stack.pop_back();
            const int x = static_cast<int>(c & 0xFFFFu), y = static_cast<int>(c >> 16);
            const std::size_t row = static_cast<std::size_t>(y) * W;
            if (ws_.mark[row + static_cast<std::size_t>(x)] == ws_.gen) continue;  // claimed meanwhile
            int xl = x, xr = x;
            while (xl > 0 && bright(row + static_cast<std::size_t>(xl - 1))) --xl;
            while (xr + 1 < w_ && bright(row + static_cast<std::size_t>(xr + 1))) ++xr;
            // Claim the run and add it to the sums (coordinates relative to the seed).
            std::int64_t rsx = 0, rsxx = 0, rsv = 0, rsvx = 0;
            for (int px = xl; px <= xr; ++px) {
                const std::size_t i = row + static_cast<std::size_t>(px);
                ws_.mark[i] = ws_.gen;
                const std::int64_t v = img_[i], dx = px - sx;
                rsx += dx;
                rsxx += dx * dx;
                rsv += v;
                rsvx += v * dx;
                m.peak = std::max(m.peak, static_cast<unsigned>(v));
                m.saturated += img_[i] >= sat_;
            }
            const std::int64_t len = xr - xl + 1, dy = y - sy;
            m.n += len;
            m.sx += rsx;
            m.sxx += rsxx;
            m.sy += len * dy;
            m.syy += len * dy * dy;
            m.sxy += rsx * dy;
            m.sv += rsv;
            m.svx += rsvx;
            m.svy += rsv * dy;
            m.x0 = std::min(m.x0, xl);
            m.x1 = std::max(m.x1, xr);
            m.y0 = std::min(m.y0, y);
            m.y1 = std::max(m.y1, y);
            flooded_ += static_cast<std::size_t>(len);
            if (flooded_ > bright_limit_) return false;
            const int nx0 = std::max(xl - 1, 0), nx1 = std::min(xr + 1, w_ - 1);
            for (const int ny : {y - 1, y + 1}) {
                if (ny < 0 || ny >= h_) continue;
                const std::size_t nrow = static_cast<std::size_t>(ny) * W;
                for (int nx = nx0; nx <= nx1; ++nx) {
                    if (!fresh(nrow + static_cast<std::size_t>(nx))) continue;
                    stack.push_back(static_cast<std::uint32_t>(nx) | static_cast<std::uint32_t>(ny) << 16);
                    while (nx + 1 <= nx1 && fresh(nrow + static_cast<std::size_t>(nx + 1))) ++nx;
                }
            }
        }
        return true;
    }

    // Applies the rules; an accepted blob gets its grey centroid. False when there are too many.
    bool accept(const Moments& m, int sx, int sy) {
        Blob b;
        b.area = static_cast<double>(m.n);
        b.bbox = {m.x0, m.y0, m.x1 - m.x0 + 1, m.y1 - m.y0 + 1};
        RejectReason r = precheckBlob(b.area, b.bbox, params_, w_, h_);
        if (r == RejectReason::None) {
            const double n = b.area, mx = static_cast<double>(m.sx) / n, my = static_cast<double>(m.sy) / n;
            const Eigen::Vector2d axes = ellipseAxes(static_cast<double>(m.sxx) / n - mx * mx,
                                                     static_cast<double>(m.syy) / n - my * my,
                                                     static_cast<double>(m.sxy) / n - mx * my);
            b.major = axes[0];
            b.minor = axes[1];
            b.peak = m.peak;
            b.saturated_pixels = m.saturated;
            r = classifyBlob(b, params_, w_, h_);
        }
        if (r != RejectReason::None) {
            out_.rejected.add(r);
            return true;
        }
        if (static_cast<int>(out_.blobs.size()) >= params_.max_blobs) {
            out_.status = DetectionStatus::TOO_MANY_BLOBS;
            return false;
        }
        // Weights v - B with B <= threshold < v: sums of v and of coordinates give them exactly.
        const double bg = params_.weighting == CentroidWeighting::Threshold
                              ? threshold_
                              : localBackground(image_, b.bbox, params_.background_ring, threshold_);
        const double m00 = static_cast<double>(m.sv) - bg * b.area;
        b.centre = {sx + (static_cast<double>(m.svx) - bg * static_cast<double>(m.sx)) / m00,
                    sy + (static_cast<double>(m.svy) - bg * static_cast<double>(m.sy)) / m00};
        b.sum_intensity = m00;
        b.background = bg;
        out_.blobs.push_back(b);
        return true;
    }

    const Image& image_;
    const P* img_;
    int w_, h_;
    const DetectionParams& params_;
    double threshold_;
    unsigned t_ = 0, sat_ = 0;
    std::size_t bright_limit_ = 0, flooded_ = 0;
    DetectorWorkspace& ws_;
    DetectionResult& out_;
};

// Background samples for ROI mode: the border pixels of every window.
void sampleWindows(const Image& image, std::span<const Eigen::Vector2d> predictions, double radius,
                   std::vector<std::uint16_t>& samples) {
    samples.clear();
    const auto at = [&](int x, int y) -> std::uint16_t {
        const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) +
                              static_cast<std::size_t>(x);
        if (image.format == PixelFormat::Mono8) return image.bytes[i];
        return reinterpret_cast<const std::uint16_t*>(image.bytes.data())[i];
    };
    for (const Eigen::Vector2d& c : predictions) {
        Window win;
        if (!windowFor(c, radius, image.width, image.height, win)) continue;
        for (int x = win.x0; x <= win.x1; ++x) {
            samples.push_back(at(x, win.y0));
            if (win.y1 > win.y0) samples.push_back(at(x, win.y1));
        }
        for (int y = win.y0 + 1; y < win.y1; ++y) {
            samples.push_back(at(win.x0, y));
            if (win.x1 > win.x0) samples.push_back(at(win.x1, y));
        }
    }
}

// Estimate -> status / threshold fields, then the pass (unless saturated), then the message.
void run(const Image& image, const DetectionParams& params, DetectorWorkspace& ws, DetectionResult& out,
         std::span<const Eigen::Vector2d>* predictions) {
    const BackgroundEstimate est = estimateFromSamples(ws.samples, params, image.format);
    out.threshold = est.threshold;
    out.background = est.level;
    out.noise_sigma = est.sigma;
    if (est.saturated) {
        out.status = DetectionStatus::SATURATED;
        char buf[192];
        std::snprintf(buf, sizeof buf,
                      "image saturated: %.0f %% of sampled pixels above %.1f DN, %.0f %% saturated, background %.1f DN",
                      100.0 * est.bright_fraction, est.threshold, 100.0 * est.saturated_fraction, est.level);
        out.message = buf;
    } else {
        ws.beginFrame(image.width, image.height);
        const auto go = [&](auto pass) {
            if (predictions)
                pass.windows(*predictions);
            else
                pass.fullScan();
        };
        if (image.format == PixelFormat::Mono8)
            go(Pass<std::uint8_t>(image, params, est, ws, out));
        else
            go(Pass<std::uint16_t>(image, params, est, ws, out));
    }
    finishResult(out);
}

}  // namespace

Detector::Detector(DetectionParams params) : params_(params), ws_(std::make_unique<DetectorWorkspace>()) {}
Detector::~Detector() = default;
Detector::Detector(Detector&&) noexcept = default;
Detector& Detector::operator=(Detector&&) noexcept = default;

DetectionResult Detector::detect(const Image& image) {
    DetectionResult out;
    detect(image, out);
    return out;
}

void Detector::detect(const Image& image, DetectionResult& out) {
    out.clear();
    if (!validateInput(image, params_, out)) return;
    sampleGrid(image, ws_->samples);
    run(image, params_, *ws_, out, nullptr);
}

DetectionResult Detector::detectRoi(const Image& image, std::span<const Eigen::Vector2d> predictions) {
    DetectionResult out;
    detectRoi(image, predictions, out);
    return out;
}

void Detector::detectRoi(const Image& image, std::span<const Eigen::Vector2d> predictions, DetectionResult& out) {
    out.clear();
    out.full_scan = false;
    if (validateInput(image, params_, out)) {
        sampleWindows(image, predictions, params_.search_radius, ws_->samples);
        run(image, params_, *ws_, out, &predictions);
    }
    matchPredictions(predictions, params_.search_radius, out);
}

DetectionResult Detector::detectTracked(const Image& image, std::span<const Eigen::Vector2d> predictions) {
    DetectionResult out;
    detectTracked(image, predictions, out);
    return out;
}

void Detector::detectTracked(const Image& image, std::span<const Eigen::Vector2d> predictions,
                             DetectionResult& out) {
    if (!predictions.empty()) {
        detectRoi(image, predictions, out);
        if (out.ok() && out.lost.empty()) return;
        if (out.status == DetectionStatus::BAD_IMAGE || out.status == DetectionStatus::BAD_PARAMS) return;
    }
    detect(image, out);
    matchPredictions(predictions, params_.search_radius, out);
}

DetectionResult detect(const Image& image, const DetectionParams& params) { return Detector(params).detect(image); }

DetectionResult detectRoi(const Image& image, std::span<const Eigen::Vector2d> predictions,
                          const DetectionParams& params) {
    return Detector(params).detectRoi(image, predictions);
}

DetectionResult detectTracked(const Image& image, std::span<const Eigen::Vector2d> predictions,
                              const DetectionParams& params) {
    return Detector(params).detectTracked(image, predictions);
}

void matchPredictions(std::span<const Eigen::Vector2d> predictions, double radius, DetectionResult& result) {
    result.prediction_match.clear();
    result.lost.clear();
    for (std::size_t p = 0; p < predictions.size(); ++p) {
        int best = -1;
        double best_d2 = radius * radius;
        for (std::size_t b = 0; b < result.blobs.size(); ++b) {
            const double d2 = (result.blobs[b].centre - predictions[p]).squaredNorm();
            if (d2 <= best_d2) {
                best_d2 = d2;
                best = static_cast<int>(b);
            }
        }
        result.prediction_match.push_back(best);
        if (best < 0) result.lost.push_back(static_cast<int>(p));
    }
}

}  // namespace trident::detection
