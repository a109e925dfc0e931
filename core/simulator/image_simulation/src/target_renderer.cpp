#include "trident/image_simulation/target_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "trident/sdk/errors.hpp"

namespace trident::image_simulation {
namespace {

constexpr int kTargetSupersamples = 3;  // supersamples per pixel side

std::mt19937_64 targetRng(std::uint64_t seed, std::uint64_t stream) {
    std::seed_seq seq{seed, stream, std::uint64_t{0xca1b}};
    return std::mt19937_64(seq);
}

// Points along the plate's outline, in the target frame.
std::vector<Eigen::Vector3d> outline(const PlanarTarget& t, int per_edge = 16) {
    std::vector<Eigen::Vector3d> pts;
    const double xs[2] = {t.x_min_mm, t.x_max_mm}, ys[2] = {t.y_min_mm, t.y_max_mm};
    for (int k = 0; k < per_edge; ++k) {
        const double a = static_cast<double>(k) / per_edge;
        pts.emplace_back(xs[0] + a * (xs[1] - xs[0]), ys[0], 0.0);
        pts.emplace_back(xs[1], ys[0] + a * (ys[1] - ys[0]), 0.0);
        pts.emplace_back(xs[1] - a * (xs[1] - xs[0]), ys[1], 0.0);
        pts.emplace_back(xs[0], ys[1] - a * (ys[1] - ys[0]), 0.0);
    }
    return pts;
}

// In-place separable Gaussian blur of a w x h float buffer restricted to the rectangle [x0, x1] x [y0, y1].
void gaussianBlur(std::vector<float>& buf, int w, int x0, int y0, int x1, int y1, double sigma) {
    if (sigma <= 0.05) return;
    const int r = static_cast<int>(std::ceil(3.5 * sigma));
    std::vector<float> k(2 * r + 1);
    double sum = 0;
    for (int i = -r; i <= r; ++i) sum += k[i + r] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
    for (auto& v : k) v = static_cast<float>(v / sum);
    const int bw = x1 - x0 + 1, bh = y1 - y0 + 1;
    std::vector<float> line(static_cast<std::size_t>(std::max(bw, bh)) + 2 * r);
    for (int y = y0; y <= y1; ++y) {
        float* row = buf.data() + static_cast<std::size_t>(y) * w;
        for (int i = -r; i < bw + r; ++i) line[i + r] = row[std::clamp(x0 + i, x0, x1)];
        for (int x = 0; x < bw; ++x) {
            float acc = 0;
            for (int j = 0; j <= 2 * r; ++j) acc += k[j] * line[x + j];
            row[x0 + x] = acc;
        }
    }
    // Vertical pass row by row (cache friendly): out(y) = sum_j k_j in(clamp(y + j - r)).
    std::vector<float> col(static_cast<std::size_t>(bw) * bh, 0.0f);
    for (int y = 0; y < bh; ++y) {
        float* o = col.data() + static_cast<std::size_t>(y) * bw;
        for (int j = 0; j <= 2 * r; ++j) {
            const int sy = std::clamp(y0 + y + j - r, y0, y1);
            const float* in = buf.data() + static_cast<std::size_t>(sy) * w + x0;
            for (int x = 0; x < bw; ++x) o[x] += k[j] * in[x];
        }
    }
    for (int y = 0; y < bh; ++y)
        std::copy_n(col.data() + static_cast<std::size_t>(y) * bw, bw, buf.data() + static_cast<std::size_t>(y0 + y) * w + x0);
}

// Unit Gaussian noise drawn once; each image reads it from a random offset (as the LED renderer does).
const std::vector<float>& noiseTable() {
    static const std::vector<float> table = [] {
        std::vector<float> t((1u << 22) + (1u << 20));
        std::mt19937_64 rng(0x7a26e7);
        std::normal_distribution<float> n(0.0f, 1.0f);
        for (auto& v : t) v = n(rng);
        return t;
    }();
    return table;
}

Image renderCamera(const camera::CameraModel& cam, const PlanarTarget& target, const Eigen::Isometry3d& target_to_world,
                   std::uint64_t seed, std::uint64_t stream, const TargetLighting& light) {
    const int w = cam.intrinsics().width, h = cam.intrinsics().height;
    const float bg = static_cast<float>(light.background_dn);
    std::vector<float> signal(static_cast<std::size_t>(w) * h, bg);

    // Target -> camera; the plane n . X = d in the camera frame.
    const Eigen::Matrix3d R = cam.R() * target_to_world.linear();
    const Eigen::Vector3d t = cam.R() * target_to_world.translation() + cam.t();
    const Eigen::Vector3d n = R.col(2);
    const double d = n.dot(t);

    // Image bounding box of the plate (the whole image if part of it is behind the camera).
    double u0 = 1e300, v0 = 1e300, u1 = -1e300, v1 = -1e300;
    bool any_behind = false;
    for (const auto& p : outline(target)) {
        const Eigen::Vector3d c = R * p + t;
        if (c.z() < 10.0) {
            any_behind = true;
            continue;
        }
        const Eigen::Vector2d px = cam.project(target_to_world * p);
        u0 = std::min(u0, px.x()), u1 = std::max(u1, px.x()), v0 = std::min(v0, px.y()), v1 = std::max(v1, px.y());
    }
    const double pad = 4.0 * light.blur_sigma_px + 3.0;
    int x0 = 0, y0 = 0, x1 = w - 1, y1 = h - 1;
    if (!any_behind) {
        x0 = std::max(0, static_cast<int>(std::floor(u0 - pad)));
        y0 = std::max(0, static_cast<int>(std::floor(v0 - pad)));
        x1 = std::min(w - 1, static_cast<int>(std::ceil(u1 + pad)));
        y1 = std::min(h - 1, static_cast<int>(std::ceil(v1 + pad)));
    }
    const bool visible = std::abs(d) > 1e-6 && x0 <= x1 && y0 <= y1 && !(any_behind && u1 < u0);
    if (visible) {
        // Normalised undistorted coordinates on a grid of every kStride-th pixel centre around the box;
        // subsamples interpolate them bilinearly (the lens map is smooth: the error is ~1e-4 px).
        constexpr int kStride = 8;
        const int gx0 = x0 - kStride, gy0 = y0 - kStride;
        const int gw = (x1 - gx0) / kStride + 3, gh = (y1 - gy0) / kStride + 3;
        std::vector<Eigen::Vector2d> grid(static_cast<std::size_t>(gw) * gh);
        for (int gy = 0; gy < gh; ++gy) {
            for (int gx = 0; gx < gw; ++gx) {
                const Eigen::Vector3d ray =
                    cam.normalizedRay(Eigen::Vector2d(gx0 + gx * kStride, gy0 + gy * kStride));
                grid[static_cast<std::size_t>(gy) * gw + gx] = ray.head<2>();
            }
        }
        const auto rayAt = [&](double u, double v) {
            const double fx = (u - gx0) / kStride, fy = (v - gy0) / kStride;
            const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
            const double ax = fx - ix, ay = fy - iy;
            const std::size_t i00 = static_cast<std::size_t>(iy) * gw + ix;
            const Eigen::Vector2d q = (1 - ay) * ((1 - ax) * grid[i00] + ax * grid[i00 + 1]) +
                                      ay * ((1 - ax) * grid[i00 + gw] + ax * grid[i00 + gw + 1]);
            return Eigen::Vector3d(q.x(), q.y(), 1.0);
        };
        const double lit = light.white_dn - light.black_dn;
        const auto sample = [&](double u, double v) {
            const Eigen::Vector3d ray = rayAt(u, v);
            const double denom = n.dot(ray);
            const double lambda = std::abs(denom) > 1e-12 ? d / denom : -1.0;
            if (lambda > 0) {
                const Eigen::Vector3d p = R.transpose() * (lambda * ray - t);
                const double a = target.albedo(p.x(), p.y());
                if (a >= 0) return light.black_dn + lit * a;
            }
            return light.background_dn;
        };
        // Pixel-centre samples over the box and a one-pixel ring; a pixel whose 3 x 3 neighbourhood of
        // centre samples is uniform lies inside one region (features are several pixels wide) and
        // takes its centre value; the others are integrated over kTargetSupersamples x kTargetSupersamples samples.
        const int cw = x1 - x0 + 3, chh = y1 - y0 + 3;
        std::vector<double> centre(static_cast<std::size_t>(cw) * chh);
        for (int y = 0; y < chh; ++y)
            for (int x = 0; x < cw; ++x) centre[static_cast<std::size_t>(y) * cw + x] = sample(x0 - 1 + x, y0 - 1 + y);
        for (int y = y0; y <= y1; ++y) {
            for (int x = x0; x <= x1; ++x) {
                const std::size_t ci = static_cast<std::size_t>(y - y0 + 1) * cw + (x - x0 + 1);
                const double c = centre[ci];
                bool uniform = true;
                for (int dy = -1; dy <= 1 && uniform; ++dy)
                    for (int dx = -1; dx <= 1 && uniform; ++dx)
                        uniform = centre[ci + static_cast<std::ptrdiff_t>(dy) * cw + dx] == c;
                if (uniform) {
                    signal[static_cast<std::size_t>(y) * w + x] = static_cast<float>(c);
                    continue;
                }
                double acc = 0;
                for (int sy = 0; sy < kTargetSupersamples; ++sy) {
                    const double v = y + (sy + 0.5) / kTargetSupersamples - 0.5;
                    for (int sx = 0; sx < kTargetSupersamples; ++sx) acc += sample(x + (sx + 0.5) / kTargetSupersamples - 0.5, v);
                }
                signal[static_cast<std::size_t>(y) * w + x] = static_cast<float>(acc / (kTargetSupersamples * kTargetSupersamples));
            }
        }
        gaussianBlur(signal, w, x0, y0, x1, y1, light.blur_sigma_px);
    }

    auto rng = targetRng(seed, stream);
    const auto& table = noiseTable();
    const float sigma = static_cast<float>(light.read_noise_dn);
    Image img;
    img.width = w;
    img.height = h;
    img.format = PixelFormat::Mono8;
    img.bytes.resize(signal.size());
    // Offsets into the table, one per row (rows wrap around the table's end).
    std::uniform_int_distribution<std::size_t> offset(0, table.size() - 1);
    for (int y = 0; y < h; ++y) {
        std::size_t o = offset(rng);
        for (int x = 0; x < w; ++x, ++o) {
            if (o == table.size()) o = 0;
            const std::size_t i = static_cast<std::size_t>(y) * w + x;
            img.bytes[i] = static_cast<std::uint8_t>(std::clamp(signal[i] + sigma * table[o] + 0.5f, 0.0f, 255.0f));
        }
    }
    return img;
}

}  // namespace

double PlanarTarget::albedo(double x, double y) const {
    if (!(x >= x_min_mm && x <= x_max_mm && y >= y_min_mm && y <= y_max_mm)) return -1.0;
    if (pattern == Pattern::CHESSBOARD) {
        const double i = std::floor(x / square_mm), j = std::floor(y / square_mm);
        if (i < -1 || i > cols - 1 || j < -1 || j > rows - 1) return 1.0;
        return (static_cast<long long>(i + j) % 2 == 0) ? 0.0 : 1.0;
    }
    if (texture_width <= 0 || texture_height <= 0 ||
        texture.size() != static_cast<std::size_t>(texture_width) * texture_height)
        return 1.0;
    // Texel centres at ((k + 0.5) / W) of the plate; bilinear.
    const double tx = (x - x_min_mm) / (x_max_mm - x_min_mm) * texture_width - 0.5;
    const double ty = (y - y_min_mm) / (y_max_mm - y_min_mm) * texture_height - 0.5;
    const int ix = static_cast<int>(std::floor(tx)), iy = static_cast<int>(std::floor(ty));
    const double ax = tx - ix, ay = ty - iy;
    const auto at = [&](int u, int v) {
        u = std::clamp(u, 0, texture_width - 1);
        v = std::clamp(v, 0, texture_height - 1);
        return texture[static_cast<std::size_t>(v) * texture_width + u] / 255.0;
    };
    return (1 - ay) * ((1 - ax) * at(ix, iy) + ax * at(ix + 1, iy)) + ay * ((1 - ax) * at(ix, iy + 1) + ax * at(ix + 1, iy + 1));
}

PlanarTarget chessboardTarget(int cols, int rows, double square_mm, double margin_mm) {
    if (cols < 2 || rows < 2 || !(square_mm > 0) || !(margin_mm >= 0))
        throw Error("chessboardTarget: need at least 2 x 2 inner corners, a positive square and a margin >= 0");
    PlanarTarget t;
    t.pattern = PlanarTarget::Pattern::CHESSBOARD;
    t.cols = cols;
    t.rows = rows;
    t.square_mm = square_mm;
    t.x_min_mm = -square_mm - margin_mm;
    t.y_min_mm = -square_mm - margin_mm;
    t.x_max_mm = cols * square_mm + margin_mm;
    t.y_max_mm = rows * square_mm + margin_mm;
    return t;
}

std::map<std::string, Image> renderTarget(const camera::CameraRig& rig, const PlanarTarget& target,
                                          const Eigen::Isometry3d& target_to_world, std::uint64_t seed,
                                          const TargetLighting& lighting) {
    std::map<std::string, Image> out;
    for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
        out[rig.cameras[c].name()] = renderCamera(rig.cameras[c], target, target_to_world, seed, c, lighting);
    }
    return out;
}

bool targetFullyVisible(const camera::CameraModel& cam, const PlanarTarget& target,
                        const Eigen::Isometry3d& target_to_world, double margin_px) {
    for (const auto& p : outline(target)) {
        const Eigen::Vector3d X = target_to_world * p;
        if (!cam.isInFront(X, 10.0)) return false;
        if (!cam.isInImage(cam.project(X), margin_px)) return false;
    }
    // The board must face the camera (its +z points away from the camera centre).
    const Eigen::Vector3d normal = target_to_world.linear().col(2);
    return normal.dot(target_to_world.translation() - cam.center()) > 0;
}

std::vector<Eigen::Isometry3d> boardPosesForCalibration(const camera::CameraRig& rig, const PlanarTarget& target,
                                                        int n, std::uint64_t seed, const PoseSpreadSpec& spread) {
    if (n < 1) throw Error("boardPosesForCalibration: need at least one pose");
    auto rng = targetRng(seed, 0xb0a4d);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const Eigen::Vector3d centre(0.5 * (target.x_min_mm + target.x_max_mm), 0.5 * (target.y_min_mm + target.y_max_mm), 0);
    // Half field of view of the middle (or first) camera, for the lateral draws.
    const camera::CameraModel& ref = rig.find(camera::kMiddle) ? rig.at(camera::kMiddle) : rig.cameras.at(0);
    const double half_w = 0.5 * ref.intrinsics().width / ref.K()(0, 0);
    const double half_h = 0.5 * ref.intrinsics().height / ref.K()(1, 1);
    const double max_tilt = spread.max_tilt_deg * std::numbers::pi / 180.0;
    std::vector<Eigen::Isometry3d> poses;
    for (int k = 0; k < n; ++k) {
        bool found = false;
        for (int attempt = 0; attempt < 2000 && !found; ++attempt) {
            const double shrink = 1.0 - 0.9 * attempt / 2000.0;
            const double depth =
                spread.depth_min_mm + (spread.depth_max_mm - spread.depth_min_mm) * (k + u01(rng)) / n;
            const Eigen::Vector3d pos((2 * u01(rng) - 1) * 0.5 * shrink * half_w * depth,
                                      (2 * u01(rng) - 1) * 0.5 * shrink * half_h * depth, depth);
            const double axis_angle = 2 * std::numbers::pi * u01(rng);
            const double tilt = max_tilt * std::sqrt(u01(rng));
            const double roll = (2 * u01(rng) - 1) * 0.35;
            const Eigen::Matrix3d Rot =
                (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(axis_angle), std::sin(axis_angle), 0)) *
                 Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
                    .toRotationMatrix();
            Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
            pose.linear() = Rot;
            pose.translation() = pos - Rot * centre;
            bool ok = true;
            for (const auto& cam : rig.cameras) ok = ok && targetFullyVisible(cam, target, pose, spread.margin_px);
            if (ok) {
                poses.push_back(pose);
                found = true;
            }
        }
        if (!found)
            throw Error("boardPosesForCalibration: the board does not fit in every camera at depth stratum " +
                        std::to_string(k + 1) + " of " + std::to_string(n) + " (board too large?)");
    }
    return poses;
}

}  // namespace trident::image_simulation
