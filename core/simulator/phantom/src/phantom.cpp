// Generation of the synthetic jaw phantom volume and its ground truth.
#include <cmath>
#include <limits>
#include <sstream>

#include "geometry.hpp"
#include "scanner_blur.hpp"
#include "trident/phantom/phantom.hpp"
#include "trident/sdk/errors.hpp"
#include "uid.hpp"

namespace trident::phantom {
namespace {

using namespace detail;

struct Grid {
    Eigen::Vector3i dims;
    double v = 1;
    Eigen::Vector3d origin;

    Eigen::Vector3d pos(int i, int j, int k) const { return origin + v * Eigen::Vector3d(i, j, k); }
    std::size_t index(int i, int j, int k) const {
        return static_cast<std::size_t>(i) +
               static_cast<std::size_t>(dims.x()) *
                   (static_cast<std::size_t>(j) + static_cast<std::size_t>(dims.y()) * static_cast<std::size_t>(k));
    }
    // Calls f(index, position) for every voxel centre in the box [lo, hi] (mm).
    template <class F>
    void forBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, F&& f) const {
        Eigen::Vector3i a, b;
        for (int d = 0; d < 3; ++d) {
            a[d] = std::max(0, static_cast<int>(std::ceil((lo[d] - origin[d]) / v)));
            b[d] = std::min(dims[d] - 1, static_cast<int>(std::floor((hi[d] - origin[d]) / v)));
        }
        for (int k = a.z(); k <= b.z(); ++k)
            for (int j = a.y(); j <= b.y(); ++j)
                for (int i = a.x(); i <= b.x(); ++i) f(index(i, j, k), pos(i, j, k));
    }
};

double segmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const Eigen::Vector3d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (p - (a + t * ab)).norm();
}

double polylineDistance(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& line) {
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i + 1 < line.size(); ++i) d = std::min(d, segmentDistance(p, line[i], line[i + 1]));
    return d;
}

// Capsules of `radius` around each segment of `line`; `paint(index)` for voxels inside.
template <class F>
void paintTube(const Grid& g, const std::vector<Eigen::Vector3d>& line, double radius, F&& paint) {
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(radius);
    for (std::size_t s = 0; s + 1 < line.size(); ++s) {
        const Eigen::Vector3d& a = line[s];
        const Eigen::Vector3d& b = line[s + 1];
        g.forBox(a.cwiseMin(b) - r, a.cwiseMax(b) + r, [&](std::size_t idx, const Eigen::Vector3d& p) {
            if (segmentDistance(p, a, b) <= radius) paint(idx);
        });
    }
}

Eigen::Isometry3d tubePose() {
    constexpr double deg = std::numbers::pi / 180.0;
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = (Eigen::AngleAxisd(2.0 * deg, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(0.4 * deg, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(-0.3 * deg, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    t.translation() = Eigen::Vector3d(0.6, -0.5, 0.4);
    return t;
}

std::vector<Tooth> makeTeeth(const Arch& arch) {
    std::vector<Tooth> teeth;
    for (const int quadrant : {3, 4}) {
        for (int n = 1; n <= 7; ++n) {
            if (quadrant == 4 && n == 6) continue;  // 46 is missing
            const std::size_t i = static_cast<std::size_t>(n - 1);
            const double s = (quadrant == 3 ? 1.0 : -1.0) * toothCentreS(n - 1);
            Tooth t;
            t.fdi = quadrant * 10 + n;
            t.crown_mm = arch.at(s, 0.0, kCrownTopZ);
            t.apex_mm = arch.at(s, 0.0, -kRootLength[i]);
            t.radius_mm = 0.45 * kToothWidth[i];
            teeth.push_back(t);
        }
    }
    return teeth;
}

// Radius of a tooth at height h above its apex (conical root, cylindrical crown with a bevelled top).
double toothRadius(double h, double length, double r) {
    const double hc = length - (kCrownTopZ - kCementoEnamelZ);
    const std::array<std::array<double, 2>, 5> profile{
        {{0.0, 0.3 * r}, {hc, 0.65 * r}, {hc + 1.5, r}, {length - 0.8, r}, {length, 0.75 * r}}};
    for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
        if (h <= profile[i + 1][0]) {
            const double u = (h - profile[i][0]) / (profile[i + 1][0] - profile[i][0]);
            return profile[i][1] + u * (profile[i + 1][1] - profile[i][1]);
        }
    }
    return 0.0;
}

// Deterministic Gaussian noise: a splitmix64 sequence and Marsaglia's polar method.
class Noise {
public:
    explicit Noise(std::uint64_t seed) : state_(mix64(seed ^ 0x74726964656e74ULL)) {}
    double normal() {
        if (has_spare_) {
            has_spare_ = false;
            return spare_;
        }
        double u, v, r2;
        do {
            u = 2.0 * uniform() - 1.0;
            v = 2.0 * uniform() - 1.0;
            r2 = u * u + v * v;
        } while (r2 >= 1.0 || r2 == 0.0);
        const double f = std::sqrt(-2.0 * std::log(r2) / r2);
        spare_ = v * f;
        has_spare_ = true;
        return u * f;
    }

private:
    double uniform() { return static_cast<double>(mix64(state_++) >> 11) * 0x1.0p-53; }  // [0, 1)
    std::uint64_t state_;
    double spare_ = 0;
    bool has_spare_ = false;
};

std::string uidKey(const PhantomOptions& o, const char* role) {
    std::ostringstream s;
    s.precision(17);
    s << "trident-phantom/" << role << "/" << o.seed << "/" << o.voxel_mm << "/" << o.noise_hu << "/" << o.blur_mm << "/"
      << o.scatter_hu;
    return s.str();
}

void validate(const PhantomOptions& o) {
    if (!(o.voxel_mm >= 0.1 && o.voxel_mm <= 2.0)) {
        throw ConfigError("phantom options: voxel_mm", "expected 0.1 .. 2 mm, got " + std::to_string(o.voxel_mm));
    }
    if (!(o.noise_hu >= 0.0 && o.noise_hu <= 500.0)) {
        throw ConfigError("phantom options: noise_hu", "expected 0 .. 500 HU, got " + std::to_string(o.noise_hu));
    }
    if (!(o.blur_mm >= 0.0 && o.blur_mm <= 2.0)) {
        throw ConfigError("phantom options: blur_mm", "expected 0 .. 2 mm, got " + std::to_string(o.blur_mm));
    }
    if (!(o.scatter_hu >= 0.0 && o.scatter_hu <= 500.0)) {
        throw ConfigError("phantom options: scatter_hu", "expected 0 .. 500 HU, got " + std::to_string(o.scatter_hu));
    }
}

}  // namespace

FiducialLayout uTubeLayout() {
    // Eight beads on the tube, alternating buccal/lingual and at varied heights (tube frame, mm); the
    // 46 site lies inside their hull seen from above. Same values as resources/fiducials/u_tube.json.
    return {"u_tube",
            1.5,
            {{-28.712, 35.316, 11.000},
             {-25.141, 25.858, 9.500},
             {-18.828, 22.147, 12.000},
             {-13.125, 6.994, 10.500},
             {1.147, -1.443, 11.500},
             {11.571, 8.253, 9.500},
             {21.980, 19.489, 11.000},
             {25.084, 35.608, 10.000}}};
}

Phantom generateJawPhantom(const PhantomOptions& options) {
    validate(options);
    const Arch arch;
    Grid g;
    g.v = options.voxel_mm;
    for (int d = 0; d < 3; ++d) {
        const double span = kFovMax[static_cast<std::size_t>(d)] - kFovMin[static_cast<std::size_t>(d)];
        g.dims[d] = static_cast<int>(std::lround(span / g.v));
        g.origin[d] = kFovMin[static_cast<std::size_t>(d)] + 0.5 * g.v;
    }
    std::vector<std::int16_t> vox(static_cast<std::size_t>(g.dims.prod()), hu(kAirHu));

    // Mandible body: the cross-section normal to the arch is a superellipse |u/w|^4 + |(z - zc)/h|^4 <= 1
    // with a cortical shell; (s, u) depend on (x, y) only, so each column is two z intervals.
    const double h = 0.5 * kBodyHeight, zc = -h, hi = h - kCorticalThickness;
    const auto zRange = [&](double lo_mm, double hi_mm, int& k0, int& k1) {
        k0 = std::max(0, static_cast<int>(std::ceil((lo_mm - g.origin.z()) / g.v)));
        k1 = std::min(g.dims.z() - 1, static_cast<int>(std::floor((hi_mm - g.origin.z()) / g.v)));
    };
    for (int j = 0; j < g.dims.y(); ++j) {
        for (int i = 0; i < g.dims.x(); ++i) {
            const Eigen::Vector3d p = g.pos(i, j, 0);
            const double t = arch.closestT(p.x(), p.y());
            const double s = arch.sOfT(t);
            if (std::abs(s) > kArchEndS) continue;
            const double u = std::abs((p.head<2>() - arch.point(t)).dot(arch.buccal(t)));
            const double w = bodyHalfWidth(s), wi = w - kCorticalThickness;
            if (u >= w) continue;
            const double zo = h * std::pow(1.0 - std::pow(u / w, kSuperellipsePower), 1.0 / kSuperellipsePower);
            double zi = -1.0;
            if (u < wi && std::abs(s) <= kArchEndS - kCorticalThickness) {
                zi = hi * std::pow(1.0 - std::pow(u / wi, kSuperellipsePower), 1.0 / kSuperellipsePower);
            }
            int k0, k1;
            zRange(zc - zo, zc + zo, k0, k1);
            for (int k = k0; k <= k1; ++k) {
                const double z = g.origin.z() + g.v * k;
                vox[g.index(i, j, k)] = hu(std::abs(z - zc) <= zi ? kCancellousHu : kCorticalHu);
            }
        }
    }

    PhantomTruth truth;
    // Right mandibular canal (soft tissue inside the bone).
    for (double s = kCanalStartS; s <= kCanalEndS + 1e-9; s += 1.0) {
        truth.canal_path_mm.push_back(arch.at(s, canalOffset(s), -canalDepth(s)));
    }
    truth.canal_radius_mm = kCanalRadius;
    paintTube(g, truth.canal_path_mm, kCanalRadius, [&](std::size_t idx) {
        if (vox[idx] >= hu(kCancellousHu)) vox[idx] = hu(kSoftTissueHu);
    });

    // Teeth: dentine roots in the bone, enamel crowns above the crest.
    truth.teeth = makeTeeth(arch);
    for (const auto& tooth : truth.teeth) {
        const Eigen::Vector3d axis = (tooth.crown_mm - tooth.apex_mm).normalized();
        const double length = (tooth.crown_mm - tooth.apex_mm).norm();
        const double hc = length - (kCrownTopZ - kCementoEnamelZ);
        const Eigen::Vector3d r = Eigen::Vector3d::Constant(tooth.radius_mm);
        g.forBox(tooth.apex_mm.cwiseMin(tooth.crown_mm) - r, tooth.apex_mm.cwiseMax(tooth.crown_mm) + r,
                 [&](std::size_t idx, const Eigen::Vector3d& p) {
                     const Eigen::Vector3d d = p - tooth.apex_mm;
                     const double along = d.dot(axis);
                     if (along < 0.0 || along > length) return;
                     if ((d - along * axis).norm() > toothRadius(along, length, tooth.radius_mm)) return;
                     vox[idx] = hu(along > hc ? kEnamelHu : kDentineHu);
                 });
    }

    // U-type locating tube over the occlusal surfaces, with a spherical mount around each bead.
    truth.tube_to_image = tubePose();
    const FiducialLayout layout = uTubeLayout();
    std::vector<Eigen::Vector3d> tube_line;
    for (double s = -kTubeEndS; s <= kTubeEndS + 1e-9; s += 1.0) {
        tube_line.push_back(truth.tube_to_image * arch.at(s, 0.0, kTubeZ));
    }
    const auto acrylic = [&](std::size_t idx) {
        if (vox[idx] == hu(kAirHu)) vox[idx] = hu(kTubeHu);
    };
    paintTube(g, tube_line, kTubeRadius, acrylic);
    for (const auto& b : layout.beads_mm) {
        const Eigen::Vector3d c = truth.tube_to_image * b;
        paintTube(g, {c, c}, kMountRadius, acrylic);
        truth.fiducials_mm.push_back(c);
    }
    truth.bead_diameter_mm = layout.bead_diameter_mm;

    // Beads with partial-volume edges: the fraction of each voxel inside the sphere (8^3 sub-samples
    // where the surface crosses the voxel) blends the bead HU over what is there.
    const double radius = 0.5 * layout.bead_diameter_mm, half_diag = 0.5 * std::sqrt(3.0) * g.v;
    constexpr int kSub = 8;
    for (const auto& c : truth.fiducials_mm) {
        const Eigen::Vector3d r = Eigen::Vector3d::Constant(radius + g.v);
        g.forBox(c - r, c + r, [&](std::size_t idx, const Eigen::Vector3d& p) {
            const double d = (p - c).norm();
            double f = 0.0;
            if (d <= radius - half_diag) {
                f = 1.0;
            } else if (d < radius + half_diag) {
                int inside = 0;
                for (int a = 0; a < kSub; ++a)
                    for (int b = 0; b < kSub; ++b)
                        for (int e = 0; e < kSub; ++e) {
                            const Eigen::Vector3d q =
                                p + g.v * (Eigen::Vector3d(a, b, e) + Eigen::Vector3d::Constant(0.5 - 0.5 * kSub)) / kSub;
                            inside += (q - c).squaredNorm() <= radius * radius;
                        }
                f = static_cast<double>(inside) / (kSub * kSub * kSub);
            }
            if (f > 0.0) vox[idx] = hu(vox[idx] + f * (kBeadHu - vox[idx]));
        });
    }

    // The scanner: its point spread, then scatter (cupping: lower HU towards the axis of the field, quadratic
    // in the distance from it, zero at the field's edge), then seeded Gaussian noise over the whole volume.
    if (options.blur_mm > 0.0) detail::gaussianBlur(vox, {g.dims.x(), g.dims.y(), g.dims.z()}, g.v, options.blur_mm);
    if (options.scatter_hu > 0.0) {
        const Eigen::Vector2d centre(0.5 * (kFovMin[0] + kFovMax[0]), 0.5 * (kFovMin[1] + kFovMax[1]));
        const double radius = 0.5 * std::hypot(kFovMax[0] - kFovMin[0], kFovMax[1] - kFovMin[1]);
        for (int k = 0; k < g.dims.z(); ++k)
            for (int j = 0; j < g.dims.y(); ++j)
                for (int i = 0; i < g.dims.x(); ++i) {
                    const Eigen::Vector3d p = g.pos(i, j, k);
                    const double r = (p.head<2>() - centre).norm() / radius;
                    auto& x = vox[g.index(i, j, k)];
                    if (x > hu(kAirHu)) x = hu(x - options.scatter_hu * (1.0 - r * r));
                }
    }
    // Seeded Gaussian noise over the whole volume.
    if (options.noise_hu > 0.0) {
        Noise noise(options.seed);
        for (auto& x : vox) x = hu(x + options.noise_hu * noise.normal());
    }

    // The 46 site: the crest over the missing tooth, the vertical implant axis and the bone above the canal.
    const double s46 = -toothCentreS(5);
    truth.site46_crest_mm = arch.at(s46, 0.0, 0.0);
    truth.site46_axis = -Eigen::Vector3d::UnitZ();
    const auto inCanal = [&](double depth) {
        return polylineDistance(truth.site46_crest_mm + depth * truth.site46_axis, truth.canal_path_mm) <=
               truth.canal_radius_mm;
    };
    double lo = 0.0, hi_depth = 0.0;
    while (hi_depth < kBodyHeight && !inCanal(hi_depth)) lo = hi_depth, hi_depth += 0.05;
    for (int it = 0; it < 50; ++it) {
        const double mid = 0.5 * (lo + hi_depth);
        (inCanal(mid) ? hi_depth : lo) = mid;
    }
    truth.site46_bone_height_mm = hi_depth;

    truth.study_uid = derivedUid(uidKey(options, "study"));
    truth.series_uid = derivedUid(uidKey(options, "series"));
    truth.frame_of_reference_uid = derivedUid(uidKey(options, "frame"));

    Phantom out;
    out.volume.series_uid = truth.series_uid;
    out.volume.modality = "CT";
    out.volume.dims = g.dims;
    out.volume.spacing = Eigen::Vector3d::Constant(g.v);
    out.volume.origin = g.origin;
    out.volume.direction = Eigen::Matrix3d::Identity();
    out.volume.voxels = std::move(vox);
    out.truth = std::move(truth);
    return out;
}

}  // namespace trident::phantom
