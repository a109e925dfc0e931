#pragma once
// Synthetic NIR frames for the detection tests and benchmark: blurred discs (a disc of radius r
// convolved with a Gaussian, integrated over each pixel by supersampling) on a flat background,
// Gaussian read noise from a seeded RNG, quantised to Mono8 / Mono16 with clipping.
// Pixel (col, row) has its centre at (col, row), as in the detector.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "trident/sdk/image.hpp"

namespace trident::detection::test {

// Radial profile of a unit disc of radius r blurred by a Gaussian of sigma s, normalised to 1 at the
// centre: P(rho) = int_{-pi/2}^{pi/2} phi_s(r sin(t) - rho) erf(r cos(t) / (s sqrt 2)) r cos(t) dt
// (u = r sin t), tabulated every 0.002 px and interpolated linearly.
class DiscProfile {
public:
    DiscProfile(double radius, double blur) : radius_(radius), blur_(blur), extent_(radius + 7.0 * blur) {
        const int n = static_cast<int>(extent_ / kStep) + 2;
        table_.resize(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) table_[static_cast<std::size_t>(i)] = integral(i * kStep);
        const double p0 = table_[0];
        for (double& v : table_) v /= p0;
    }
    double extent() const { return extent_; }
    double operator()(double rho) const {
        const double u = rho / kStep;
        const std::size_t i = static_cast<std::size_t>(u);
        if (i + 1 >= table_.size()) return 0.0;
        const double f = u - static_cast<double>(i);
        return table_[i] * (1.0 - f) + table_[i + 1] * f;
    }

private:
    static constexpr double kStep = 0.002;
    double integral(double rho) const {
        const int n = 240;  // Simpson, even: the integrand is smooth in t (converged to 1e-10)
        const double a = -std::numbers::pi / 2, h = std::numbers::pi / n;
        double sum = 0.0;
        for (int k = 0; k <= n; ++k) {
            const double t = a + k * h, u = radius_ * std::sin(t), c = radius_ * std::cos(t);
            const double g = std::exp(-0.5 * (u - rho) * (u - rho) / (blur_ * blur_));
            const double f = g * std::erf(c / (blur_ * std::numbers::sqrt2)) * c;
            sum += f * (k == 0 || k == n ? 1 : (k % 2 ? 4 : 2));
        }
        return sum * h / 3.0;
    }
    double radius_, blur_, extent_;
    std::vector<double> table_;
};

// A blurred disc at (x, y) with the given peak (DN, background included), or with length > 0 a
// capsule (the disc's edge profile around a segment of that length at `angle` rad): a streak.
struct Spot {
    double x = 0, y = 0;
    double radius = 5.0, blur = 0.8, peak = 240.0;
    double length = 0.0, angle = 0.0;
};

// Profiles are costly to tabulate: one per (radius, blur), kept for the process (not thread-safe).
inline const DiscProfile& profileFor(double radius, double blur) {
    static std::map<std::pair<double, double>, DiscProfile> cache;
    const auto key = std::make_pair(radius, blur);
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, DiscProfile(radius, blur)).first;
    return it->second;
}

class Canvas {
public:
    Canvas(int width, int height, double background)
        : width_(width), height_(height), background_(background),
          values_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), background) {}

    void add(const Spot& s, int supersample = 8) { add(s, profileFor(s.radius, s.blur), supersample); }

    // With a prebuilt profile (for many spots of one size).
    void add(const Spot& s, const DiscProfile& profile, int supersample = 8) {
        const double ux = std::cos(s.angle), uy = std::sin(s.angle), half = 0.5 * s.length;
        const double reach = profile.extent() + half + 1.0;
        const int x0 = std::max(0, static_cast<int>(std::floor(s.x - reach)));
        const int x1 = std::min(width_ - 1, static_cast<int>(std::ceil(s.x + reach)));
        const int y0 = std::max(0, static_cast<int>(std::floor(s.y - reach)));
        const int y1 = std::min(height_ - 1, static_cast<int>(std::ceil(s.y + reach)));
        const double amplitude = s.peak - background_, inv = 1.0 / supersample;
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                double sum = 0.0;
                for (int j = 0; j < supersample; ++j)
                    for (int i = 0; i < supersample; ++i) {
                        const double px = x - 0.5 + (i + 0.5) * inv - s.x, py = y - 0.5 + (j + 0.5) * inv - s.y;
                        const double along = std::clamp(px * ux + py * uy, -half, half);
                        sum += profile(std::hypot(px - along * ux, py - along * uy));
                    }
                values_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)] +=
                    amplitude * sum * inv * inv;
            }
    }

    // Fills a rectangle with a constant level (e.g. saturation, a hand).
    void fill(int x0, int y0, int x1, int y1, double level) {
        for (int y = std::max(0, y0); y <= std::min(height_ - 1, y1); ++y)
            for (int x = std::max(0, x0); x <= std::min(width_ - 1, x1); ++x)
                values_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)] =
                    level;
    }

    // value * scale + N(0, noise_sigma), rounded and clipped to the format's range.
    Image toImage(PixelFormat format, double noise_sigma = 0.0, std::uint64_t seed = 1, double scale = 1.0) const {
        Image im;
        im.width = width_;
        im.height = height_;
        im.format = format;
        const double max_value = format == PixelFormat::Mono8 ? 255.0 : 65535.0;
        im.bytes.resize(values_.size() * static_cast<std::size_t>(im.bytesPerPixel()));
        std::mt19937_64 rng(seed);
        std::normal_distribution<double> noise(0.0, noise_sigma > 0.0 ? noise_sigma : 1.0);
        for (std::size_t i = 0; i < values_.size(); ++i) {
            double v = values_[i] * scale + (noise_sigma > 0.0 ? noise(rng) : 0.0);
            v = std::clamp(std::round(v), 0.0, max_value);
            if (format == PixelFormat::Mono8) {
                im.bytes[i] = static_cast<std::uint8_t>(v);
            } else {
                const auto q = static_cast<std::uint16_t>(v);
                std::memcpy(im.bytes.data() + 2 * i, &q, 2);
            }
        }
        return im;
    }

private:
    int width_, height_;
    double background_;
    std::vector<double> values_;
};

// Mono8 -> Mono16 with every value times `factor` (257 maps 255 to 65535).
inline Image scaleTo16(const Image& im8, unsigned factor = 257) {
    Image im;
    im.width = im8.width;
    im.height = im8.height;
    im.format = PixelFormat::Mono16;
    im.bytes.resize(im8.bytes.size() * 2);
    for (std::size_t i = 0; i < im8.bytes.size(); ++i) {
        const auto q = static_cast<std::uint16_t>(im8.bytes[i] * factor);
        std::memcpy(im.bytes.data() + 2 * i, &q, 2);
    }
    return im;
}

// The benchmark / integration scene: 2048 x 1088, background 10 DN, sigma 2 DN, 7 LED discs of
// 6..16 px diameter near saturation and 3 spurious blobs (a small faint one, a streak, a dim one).
struct Scene {
    std::vector<Spot> leds, spurious;
};

inline Scene standardScene() {
    Scene s;
    const double r[7] = {3.0, 4.0, 5.0, 5.5, 6.5, 7.0, 8.0};
    const double pos[7][2] = {{300.3, 200.7}, {612.8, 540.1}, {1020.5, 300.25}, {1400.1, 800.9},
                              {1800.6, 150.4}, {900.9, 900.3}, {200.2, 950.6}};
    for (int i = 0; i < 7; ++i) s.leds.push_back({pos[i][0], pos[i][1], r[i], 0.8, 235.0 + 2 * i});
    s.spurious.push_back({1500.4, 400.6, 0.8, 0.6, 60.0});                   // small, faint
    s.spurious.push_back({700.2, 250.5, 2.0, 0.8, 200.0, 30.0, 0.4});       // streak
    s.spurious.push_back({1200.7, 1000.2, 4.0, 1.5, 70.0});                  // dim reflection
    return s;
}

inline Canvas renderScene(const Scene& scene) {
    Canvas c(2048, 1088, 10.0);
    for (const Spot& s : scene.leds) c.add(s);
    for (const Spot& s : scene.spurious) c.add(s);
    return c;
}

}  // namespace trident::detection::test
