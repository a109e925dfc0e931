// Post-operative CBCT of the drilled phantom (see postop.hpp for the rendering model).
#include "trident/phantom/postop.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "geometry.hpp"
#include "trident/sdk/errors.hpp"
#include "uid.hpp"

namespace trident::phantom {
namespace {

constexpr double kTubeCutZ = 6.8;  // pre-op z above which the locating tube is taken off (crowns end at 6.5)

// Trilinear lookup in the noise-free fine rendering; air outside it.
class Source {
public:
    Source(const Volume& v, double scale, const Eigen::Vector3d& fixed)
        : v_(v), inv_(1.0 / v.spacing.x()), scale_(scale), fixed_(fixed) {}
    double at(const Eigen::Vector3d& x) const {
        const Eigen::Vector3d p = fixed_ + (x - fixed_) / scale_;
        const Eigen::Vector3d f = (p - v_.origin) * inv_;
        const int i = static_cast<int>(std::floor(f.x())), j = static_cast<int>(std::floor(f.y())),
                  k = static_cast<int>(std::floor(f.z()));
        if (i < 0 || j < 0 || k < 0 || i + 1 >= v_.dims.x() || j + 1 >= v_.dims.y() || k + 1 >= v_.dims.z()) {
            return kAirHu;
        }
        const double u = f.x() - i, w = f.y() - j, t = f.z() - k;
        const auto val = [&](int a, int b, int c) {
            return static_cast<double>(v_.voxels[static_cast<std::size_t>(i + a) +
                                                 static_cast<std::size_t>(v_.dims.x()) *
                                                     (static_cast<std::size_t>(j + b) +
                                                      static_cast<std::size_t>(v_.dims.y()) *
                                                          static_cast<std::size_t>(k + c))]);
        };
        const double c00 = val(0, 0, 0) + u * (val(1, 0, 0) - val(0, 0, 0));
        const double c10 = val(0, 1, 0) + u * (val(1, 1, 0) - val(0, 1, 0));
        const double c01 = val(0, 0, 1) + u * (val(1, 0, 1) - val(0, 0, 1));
        const double c11 = val(0, 1, 1) + u * (val(1, 1, 1) - val(0, 1, 1));
        const double c0 = c00 + w * (c10 - c00), c1 = c01 + w * (c11 - c01);
        return c0 + t * (c1 - c0);
    }

private:
    const Volume& v_;
    double inv_, scale_;
    Eigen::Vector3d fixed_;
};

// The implant (or hole) in the pre-op frame: a flat-ended cylinder.
struct Cylinder {
    Eigen::Vector3d a, axis;
    double length = 0, radius = 0;
    // Inside when when along in [0, length] and radial <= radius.
    bool inside(const Eigen::Vector3d& p) const {
        const Eigen::Vector3d d = p - a;
        const double along = d.dot(axis);
        return along >= 0.0 && along <= length && (d - along * axis).squaredNorm() <= radius * radius;
    }
    double distance(const Eigen::Vector3d& p) const {  // to the solid, 0 inside (Euclidean, flat ends)
        const Eigen::Vector3d d = p - a;
        const double along = d.dot(axis);
        const double radial = (d - along * axis).norm();
        const double da = std::max({0.0, -along, along - length}), dr = std::max(0.0, radial - radius);
        return std::hypot(da, dr);
    }
    double depth(const Eigen::Vector3d& p) const {  // distance inside the surface, <= 0 outside
        const Eigen::Vector3d d = p - a;
        const double along = d.dot(axis);
        return std::min({along, length - along, radius - (d - along * axis).norm()});
    }
};

class PostopNoise {  // splitmix64 and Marsaglia's polar method
public:
    explicit PostopNoise(std::uint64_t seed) : state_(detail::mix64(seed ^ 0x706f73746f70ULL)) {}
    double normal() {
        double u, v, r2;
        do {
            u = 2.0 * uniform() - 1.0;
            v = 2.0 * uniform() - 1.0;
            r2 = u * u + v * v;
        } while (r2 >= 1.0 || r2 == 0.0);
        return u * std::sqrt(-2.0 * std::log(r2) / r2);
    }

private:
    double uniform() { return static_cast<double>(detail::mix64(state_++) >> 11) * 0x1.0p-53; }
    std::uint64_t state_;
};

void validate(const ImplantPlacement& actual, const PostopOptions& o) {
    const auto bad = [](const char* field, const std::string& what) {
        throw ConfigError(std::string("postop options: ") + field, what);
    };
    if (!actual.entry_mm.allFinite() || !actual.apex_mm.allFinite() || (actual.apex_mm - actual.entry_mm).norm() < 1.0) {
        bad("actual", "the implant's entry and apex must be finite and at least 1 mm apart");
    }
    if (!(actual.diameter_mm > 0.5 && actual.diameter_mm < 10.0)) bad("actual.diameter_mm", "expected 0.5 .. 10 mm");
    if (!(o.voxel_mm >= 0.1 && o.voxel_mm <= 2.0)) bad("voxel_mm", "expected 0.1 .. 2 mm");
    if (!(o.noise_hu >= 0.0 && o.noise_hu <= 500.0)) bad("noise_hu", "expected 0 .. 500 HU");
    if (!(o.source_voxel_mm >= 0.1 && o.source_voxel_mm <= 1.0)) bad("source_voxel_mm", "expected 0.1 .. 1 mm");
    if (!(o.anatomy_scale >= 0.5 && o.anatomy_scale <= 2.0)) bad("anatomy_scale", "expected 0.5 .. 2");
    if (o.supersample < 1 || o.supersample > 6) bad("supersample", "expected 1 .. 6");
    if (o.implant_supersample < 1 || o.implant_supersample > 8) bad("implant_supersample", "expected 1 .. 8");
    if (!(o.fov_size_mm.minCoeff() >= 4.0 * o.voxel_mm) || !o.fov_centre_mm.allFinite()) {
        bad("fov_size_mm", "the field of view must be finite and at least 4 voxels wide");
    }
    const Eigen::Matrix3d r = o.postop_to_preop.linear();
    if (!o.postop_to_preop.matrix().allFinite() || (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
        r.determinant() < 0.0) {
        bad("postop_to_preop", "expected a rigid transform (a rotation and a translation)");
    }
}

// The value of one voxel: the mean over n^3 sub-points of its cube.
double renderVoxel(const Eigen::Vector3d& centre, double v, int n, const Eigen::Isometry3d& to_preop,
                   const Source& source, const Cylinder* cyl, double cyl_hu, bool tube) {
    double sum = 0.0;
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b)
            for (int c = 0; c < n; ++c) {
                const Eigen::Vector3d off = (Eigen::Vector3d(a, b, c) + Eigen::Vector3d::Constant(0.5)) / n -
                                            Eigen::Vector3d::Constant(0.5);
                const Eigen::Vector3d p = to_preop * (centre + v * off);
                if (cyl != nullptr && cyl->inside(p)) {
                    sum += cyl_hu;
                } else if (!tube && p.z() > kTubeCutZ) {
                    sum += kAirHu;
                } else {
                    sum += source.at(p);
                }
            }
    return sum / (n * n * n);
}

// Radial streaks in each axial (post-op z) slice the implant crosses, from the implant's centre in
// that slice; nothing inside the metal.
double streak(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
              double amplitude, int rays) {
    const double z0 = std::min(a.z(), b.z()) - radius, z1 = std::max(a.z(), b.z()) + radius;
    if (p.z() < z0 || p.z() > z1) return 0.0;
    const Eigen::Vector3d d = b - a;
    const double u = std::abs(d.z()) > 1e-9 ? std::clamp((p.z() - a.z()) / d.z(), 0.0, 1.0) : 0.5;
    const Eigen::Vector2d c = (a + u * d).head<2>();
    const Eigen::Vector2d q = p.head<2>() - c;
    const double r = q.norm();
    if (r <= radius) return 0.0;
    const double phi = std::atan2(q.y(), q.x());
    const double wave = std::cos(rays * phi + 0.7);
    const double sharp = std::copysign(std::pow(std::abs(wave), 6.0), wave);
    return amplitude * sharp / (1.0 + (r - radius) / 5.0);
}

std::string uidKey(const PostopOptions& o, const ImplantPlacement& a) {
    std::ostringstream s;
    s.precision(17);
    s << "trident-postop/" << o.seed << "/" << o.voxel_mm << "/" << o.noise_hu << "/" << a.entry_mm.transpose() << "/"
      << a.apex_mm.transpose() << "/" << static_cast<int>(o.content);
    return s.str();
}

}  // namespace

Eigen::Isometry3d rigidFromEuler(double rx_deg, double ry_deg, double rz_deg, const Eigen::Vector3d& t_mm) {
    constexpr double deg = std::numbers::pi / 180.0;
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = (Eigen::AngleAxisd(rz_deg * deg, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(ry_deg * deg, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(rx_deg * deg, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    t.translation() = t_mm;
    return t;
}

PostopPhantom generatePostopPhantom(const PhantomOptions& preop, const ImplantPlacement& actual,
                                    const PostopOptions& options) {
    validate(actual, options);
    PhantomOptions fine = preop;
    fine.voxel_mm = options.source_voxel_mm;
    fine.noise_hu = 0.0;
    const Phantom anatomy = generateJawPhantom(fine);
    const Source source(anatomy.volume, options.anatomy_scale, anatomy.truth.site46_crest_mm);

    const Eigen::Isometry3d to_preop = options.postop_to_preop;
    const Eigen::Isometry3d to_postop = to_preop.inverse(Eigen::Isometry);
    Cylinder cyl;
    cyl.a = actual.entry_mm;
    cyl.length = (actual.apex_mm - actual.entry_mm).norm();
    cyl.axis = (actual.apex_mm - actual.entry_mm) / cyl.length;
    cyl.radius = 0.5 * actual.diameter_mm;
    const bool surgery = options.content != PostopContent::NOTHING;
    const double cyl_hu = options.content == PostopContent::TITANIUM_IMPLANT ? options.titanium_hu : kAirHu;

    Volume vol;
    vol.modality = "CT";
    const double v = options.voxel_mm;
    for (int d = 0; d < 3; ++d) vol.dims[d] = std::max(4, static_cast<int>(std::lround(options.fov_size_mm[d] / v)));
    vol.spacing = Eigen::Vector3d::Constant(v);
    vol.origin = options.fov_centre_mm - 0.5 * v * (vol.dims.cast<double>() - Eigen::Vector3d::Ones());
    vol.direction = Eigen::Matrix3d::Identity();
    vol.voxels.resize(static_cast<std::size_t>(vol.dims.prod()));

    const Eigen::Vector3d a_post = to_postop * actual.entry_mm, b_post = to_postop * actual.apex_mm;
    const bool streaks = options.content == PostopContent::TITANIUM_IMPLANT && options.streak_hu > 0.0;
    const double near = std::sqrt(3.0) * v;  // voxels whose cube may cross the implant surface
    PostopNoise noise(options.seed);
    std::size_t idx = 0;
    for (int k = 0; k < vol.dims.z(); ++k)
        for (int j = 0; j < vol.dims.y(); ++j)
            for (int i = 0; i < vol.dims.x(); ++i, ++idx) {
                const Eigen::Vector3d c = vol.origin + v * Eigen::Vector3d(i, j, k);
                const Eigen::Vector3d p = to_preop * c;
                double value;
                if (!surgery) {
                    value = renderVoxel(c, v, options.supersample, to_preop, source, nullptr, 0.0, options.locating_tube);
                } else {
                    const double dist = cyl.distance(p);
                    if (cyl.depth(p) > near) {
                        value = cyl_hu;  // the whole voxel cube lies inside
                    } else {
                        value = renderVoxel(c, v, dist < near ? options.implant_supersample : options.supersample,
                                            to_preop, source, &cyl, cyl_hu, options.locating_tube);
                    }
                }
                if (streaks) value += streak(c, a_post, b_post, cyl.radius, options.streak_hu, options.streak_rays);
                if (options.noise_hu > 0.0) value += options.noise_hu * noise.normal();
                vol.voxels[idx] = detail::hu(value);
            }

    PostopPhantom out;
    out.truth.series_uid = detail::derivedUid(uidKey(options, actual));
    out.truth.postop_to_preop = to_preop;
    out.truth.entry_preop_mm = actual.entry_mm;
    out.truth.apex_preop_mm = actual.apex_mm;
    out.truth.entry_postop_mm = a_post;
    out.truth.apex_postop_mm = b_post;
    out.truth.diameter_mm = actual.diameter_mm;
    out.truth.content = options.content;
    vol.series_uid = out.truth.series_uid;
    out.volume = std::move(vol);
    return out;
}

}  // namespace trident::phantom
