#include "trident/image_simulation/image_simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>

namespace trident::image_simulation {
namespace {

constexpr std::size_t kNoiseSlack = 1u << 20;  // room for the per-frame random offset
constexpr int kSuper = 3;                      // supersamples per pixel side

std::mt19937_64 frameRng(std::uint64_t seed, std::uint64_t index, std::uint64_t stream) {
    std::seed_seq seq{seed, index, stream, std::uint64_t{0x1ed5}};
    return std::mt19937_64(seq);
}

// A disc's edge is a Gaussian-blurred step: signal at distance d from the centre, noise-free.
double discSignal(double d, double radius, double peak, double blur) {
    return peak * 0.5 * std::erfc((d - radius) / (std::numbers::sqrt2 * std::max(blur, 1e-3)));
}

// Adds a blurred elliptical disc to `signal`: intensity peak * P(inside), where the edge is a
// Gaussian-blurred step, integrated over each pixel by supersampling.
void addDisc(std::vector<float>& signal, int w, int h, const Eigen::Vector2d& c, double radius, double peak,
             double blur, double elongation = 1.0, double angle = 0.0) {
    const double reach = radius * elongation + 4.0 * blur + 1.0;
    const int x0 = std::max(0, static_cast<int>(std::floor(c.x() - reach)));
    const int x1 = std::min(w - 1, static_cast<int>(std::ceil(c.x() + reach)));
    const int y0 = std::max(0, static_cast<int>(std::floor(c.y() - reach)));
    const int y1 = std::min(h - 1, static_cast<int>(std::ceil(c.y() + reach)));
    const double ca = std::cos(angle), sa = std::sin(angle);
    const double inv_edge = 1.0 / (std::numbers::sqrt2 * std::max(blur, 1e-3));
    for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
            double acc = 0.0;
            for (int sy = 0; sy < kSuper; ++sy) {
                for (int sx = 0; sx < kSuper; ++sx) {
                    const double dx = x + (sx + 0.5) / kSuper - 0.5 - c.x();
                    const double dy = y + (sy + 0.5) / kSuper - 0.5 - c.y();
                    const double u = (ca * dx + sa * dy) / elongation, v = -sa * dx + ca * dy;
                    acc += 0.5 * std::erfc((std::sqrt(u * u + v * v) - radius) * inv_edge);
                }
            }
            signal[static_cast<std::size_t>(y) * w + x] += static_cast<float>(peak * acc / (kSuper * kSuper));
        }
    }
}

bool insideMask(const std::vector<Mask>* masks, const Eigen::Vector2d& p) {
    if (!masks) return false;
    for (const auto& m : *masks) {
        if (p.x() >= m.x - 0.5 && p.x() < m.x + m.width - 0.5 && p.y() >= m.y - 0.5 && p.y() < m.y + m.height - 0.5)
            return true;
    }
    return false;
}

}  // namespace

ImageSimulator::ImageSimulator(camera::CameraRig rig, ImageSimulatorSettings settings)
    : rig_(std::move(rig)), settings_(settings) {
    std::size_t largest = 0;
    for (const auto& c : rig_.cameras) {
        largest = std::max(largest, static_cast<std::size_t>(c.intrinsics().width) * c.intrinsics().height);
    }
    noise_.resize(largest + kNoiseSlack);
    std::mt19937_64 rng(settings_.seed ^ 0x9e3779b97f4a7c15ull);
    std::normal_distribution<float> n(0.0f, 1.0f);
    for (auto& v : noise_) v = n(rng);
}

double ImageSimulator::ledRadiusPx(const camera::CameraModel& cam, const Eigen::Vector3d& world) const {
    const double z = cam.toCamera(world).z();
    const double f = 0.5 * (cam.K()(0, 0) + cam.K()(1, 1));
    return z > 0 ? f * 0.5 * settings_.led.diameter_mm / z : 0.0;
}

double ImageSimulator::bridgeSignalDn(const camera::CameraModel& cam, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b) const {
    if (!cam.isInFront(a, 10.0) || !cam.isInFront(b, 10.0)) return 0.0;
    const double gap = (cam.project(b) - cam.project(a)).norm();
    const double ra = ledRadiusPx(cam, a), rb = ledRadiusPx(cam, b);
    const auto& led = settings_.led;
    const int steps = std::max(8, static_cast<int>(std::ceil(4.0 * gap)));  // quarter-pixel steps
    double lowest = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= steps; ++k) {
        const double t = gap * k / steps;
        lowest = std::min(lowest, discSignal(t, ra, led.peak_dn, led.blur_sigma_px) +
                                      discSignal(gap - t, rb, led.peak_dn, led.blur_sigma_px));
    }
    return lowest;
}

void ImageSimulator::renderCamera(const camera::CameraModel& cam, std::size_t cam_index,
                                  const std::vector<PlacedTool>& tools, std::uint64_t index, const Faults& faults,
                                  CameraFrame& frame, TripletTruth& truth) const {
    const int w = cam.intrinsics().width, h = cam.intrinsics().height;
    const std::string& name = cam.name();
    auto rng = frameRng(settings_.seed, index, cam_index);
    const bool blocked = faults.blocked_cameras.count(name) > 0;
    const auto mask_it = faults.masks.find(name);
    const std::vector<Mask>* masks = mask_it == faults.masks.end() ? nullptr : &mask_it->second;

    std::vector<float> signal(static_cast<std::size_t>(w) * h, 0.0f);
    for (auto& m : truth.markers) {
        const PlacedTool* placed = nullptr;
        for (const auto& t : tools) {
            if (t.tool.name == m.tool) placed = &t;
        }
        const bool in_front = cam.isInFront(m.world, 10.0);
        const Eigen::Vector2d px = in_front ? cam.project(m.world) : Eigen::Vector2d(-1e9, -1e9);
        if (in_front) m.pixel[name] = px;
        const bool hidden = faults.hidden_markers.count({m.tool, m.index}) > 0;
        const double radius = ledRadiusPx(cam, m.world);
        const bool visible = placed && in_front && !blocked && !hidden && cam.isInImage(px, radius + 2.0) &&
                             !insideMask(masks, px);
        m.visible[name] = visible;
        if (visible) addDisc(signal, w, h, px, radius, settings_.led.peak_dn, settings_.led.blur_sigma_px);
    }
    if (!blocked) {
        const auto& s = settings_.spurious;
        std::uniform_real_distribution<double> ux(0.0, w - 1.0), uy(0.0, h - 1.0), u01(0.0, 1.0);
        for (int k = 0; k < s.count; ++k) {
            const Eigen::Vector2d p(ux(rng), uy(rng));
            const double r = s.radius_px_min + (s.radius_px_max - s.radius_px_min) * u01(rng);
            const double peak = s.peak_dn_min + (s.peak_dn_max - s.peak_dn_min) * u01(rng);
            const double elong = 1.0 + (s.elongation_max - 1.0) * u01(rng);
            addDisc(signal, w, h, p, r, peak, settings_.led.blur_sigma_px, elong, std::numbers::pi * u01(rng));
            truth.spurious.push_back({name, p});
        }
    }
    if (masks) {
        for (const auto& m : *masks) {
            for (int y = std::max(0, m.y); y < std::min(h, m.y + m.height); ++y) {
                for (int x = std::max(0, m.x); x < std::min(w, m.x + m.width); ++x) {
                    signal[static_cast<std::size_t>(y) * w + x] =
                        static_cast<float>(m.level_dn - settings_.sensor.background_dn);
                }
            }
        }
    }

    // Quantise background + read noise + signal.
    const std::size_t offset = std::uniform_int_distribution<std::size_t>(0, kNoiseSlack - 1)(rng);
    const float* noise = noise_.data() + offset;
    const float bg = static_cast<float>(settings_.sensor.background_dn);
    const float sigma = static_cast<float>(settings_.sensor.read_noise_dn);
    Image img;
    img.width = w;
    img.height = h;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    if (settings_.sensor.sixteen_bit) {
        img.format = PixelFormat::Mono16;
        img.bytes.resize(2 * n);
        auto* out = reinterpret_cast<std::uint16_t*>(img.bytes.data());
        for (std::size_t i = 0; i < n; ++i) {
            const float v = (bg + sigma * noise[i] + signal[i]) * 256.0f;
            out[i] = static_cast<std::uint16_t>(std::clamp(v + 0.5f, 0.0f, 65535.0f));
        }
    } else {
        img.format = PixelFormat::Mono8;
        img.bytes.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const float v = bg + sigma * noise[i] + signal[i];
            img.bytes[i] = static_cast<std::uint8_t>(std::clamp(v + 0.5f, 0.0f, 255.0f));
        }
    }
    frame.status = CameraStatus::OK;  // what the camera reports; blocking is for the tracker to see
    frame.image = std::move(img);
}

RenderedTriplet ImageSimulator::render(const std::vector<PlacedTool>& tools, std::uint64_t index,
                                       const Faults& faults) const {
    RenderedTriplet out;
    out.truth.index = index;
    out.frames.trigger_index = index;
    for (const auto& t : tools) {
        out.truth.tool_poses[t.tool.name] = t.pose;
        for (std::size_t i = 0; i < t.tool.markers.size(); ++i) {
            out.truth.markers.push_back({t.tool.name, static_cast<int>(i), t.pose * t.tool.markers[i], {}, {}});
        }
    }
    const auto base = SteadyClock::time_point{} + std::chrono::duration_cast<SteadyClock::duration>(
                                                      std::chrono::duration<double>(index / settings_.rate_hz));
    for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
        const auto& cam = rig_.cameras[c];
        CameraFrame frame;
        const auto trig = faults.trigger_offset.find(cam.name());
        frame.trigger_index = index + (trig == faults.trigger_offset.end() ? 0 : trig->second);
        const auto ts = faults.timestamp_offset_ms.find(cam.name());
        const double skew_ms = ts == faults.timestamp_offset_ms.end() ? 0.0 : ts->second;
        frame.timestamp = {base + std::chrono::duration_cast<SteadyClock::duration>(
                                      std::chrono::duration<double, std::milli>(skew_ms)),
                           frame.trigger_index};
        if (faults.missing_cameras.count(cam.name())) {
            frame.status = CameraStatus::MISSING;
            for (auto& m : out.truth.markers) m.visible[cam.name()] = false;
        } else {
            renderCamera(cam, c, tools, index, faults, frame, out.truth);
        }
        out.frames.cameras[cam.name()] = std::move(frame);
    }
    return out;
}

std::string truthToJson(const TripletTruth& truth) {
    std::ostringstream s;
    s << std::setprecision(10);
    s << "{\"frame\": " << truth.index << ", \"markers\": [";
    for (std::size_t i = 0; i < truth.markers.size(); ++i) {
        const auto& m = truth.markers[i];
        s << (i ? ", " : "") << "{\"tool\": \"" << m.tool << "\", \"index\": " << m.index << ", \"world\": ["
          << m.world.x() << ", " << m.world.y() << ", " << m.world.z() << "], \"pixels\": {";
        bool first = true;
        for (const auto& [cam, px] : m.pixel) {
            s << (first ? "" : ", ") << "\"" << cam << "\": {\"uv\": [" << px.x() << ", " << px.y()
              << "], \"visible\": " << (m.visible.at(cam) ? "true" : "false") << "}";
            first = false;
        }
        s << "}}";
    }
    s << "], \"spurious\": [";
    for (std::size_t i = 0; i < truth.spurious.size(); ++i) {
        s << (i ? ", " : "") << "{\"camera\": \"" << truth.spurious[i].camera << "\", \"uv\": ["
          << truth.spurious[i].pixel.x() << ", " << truth.spurious[i].pixel.y() << "]}";
    }
    s << "], \"tools\": {";
    bool first = true;
    for (const auto& [name, pose] : truth.tool_poses) {
        s << (first ? "" : ", ") << "\"" << name << "\": [";
        for (int r = 0; r < 4; ++r) {
            for (int c = 0; c < 4; ++c) s << (r || c ? ", " : "") << pose.matrix()(r, c);
        }
        s << "]";
        first = false;
    }
    s << "}}";
    return s.str();
}

}  // namespace trident::image_simulation
