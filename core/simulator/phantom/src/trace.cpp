// Simulated pointer traces on the phantom's analytic tooth crowns (see trace.hpp).
#include "trident/phantom/trace.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "geometry.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::phantom {
namespace {

using namespace detail;

[[noreturn]] void fail(const std::string& field, const std::string& message) {
    throw ConfigError("trace simulation: " + field, message);
}

const Tooth& findTooth(const PhantomTruth& truth, int fdi, const std::string& field) {
    for (const auto& t : truth.teeth) {
        if (t.fdi == fdi) return t;
    }
    fail(field, "tooth " + std::to_string(fdi) + " is not present in the phantom");
}

// The crown of one tooth as phantom.cpp paints it: a solid of revolution about `axis` with the
// profile of its toothRadius() above the cemento-enamel junction.
struct Crown {
    Eigen::Vector3d top;     // centre of the occlusal disc
    Eigen::Vector3d axis;    // unit, apex -> crown
    Eigen::Vector3d buccal;  // unit, perpendicular to axis, away from the arch's inside
    Eigen::Vector3d side;    // axis x buccal
    double r = 0.0;

    static constexpr double kBevelHeight = 0.8;  // the bevel spans the last 0.8 mm below the top
    static constexpr double kTopRadius = 0.75;   // of r, at the occlusal end

    Crown(const Tooth& t, const Arch& arch) : top(t.crown_mm), r(t.radius_mm) {
        axis = (t.crown_mm - t.apex_mm).normalized();
        const Eigen::Vector2d b2 = arch.buccal(arch.closestT(t.crown_mm.x(), t.crown_mm.y()));
        const Eigen::Vector3d b(b2.x(), b2.y(), 0.0);
        buccal = (b - b.dot(axis) * axis).normalized();
        side = axis.cross(buccal);
    }
    Eigen::Vector3d radial(double angle) const { return std::cos(angle) * buccal + std::sin(angle) * side; }
};

struct Sample {
    Eigen::Vector3d p, n;
};

// `extent`: the fraction of the disc's radius sampled.
Sample sampleDisc(const Crown& c, std::mt19937_64& rng, double extent) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double rho = extent * Crown::kTopRadius * c.r * std::sqrt(u(rng));
    const double angle = 2.0 * std::numbers::pi * u(rng);
    return {c.top + rho * c.radial(angle), c.axis};
}

Sample sampleBevel(const Crown& c, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double drop = (1.0 - Crown::kTopRadius) * c.r;  // radius lost over the bevel
    for (;;) {
        const double v = u(rng);  // 0 at the bottom of the bevel, 1 at the top
        const double rho = c.r - v * drop;
        if (u(rng) * c.r > rho) continue;  // uniform by area: the circumference scales with rho
        const double angle = 2.0 * std::numbers::pi * u(rng);
        const Eigen::Vector3d radial = c.radial(angle);
        const Eigen::Vector3d p = c.top - (1.0 - v) * Crown::kBevelHeight * c.axis + rho * radial;
        return {p, (Crown::kBevelHeight * radial + drop * c.axis).normalized()};
    }
}

Sample sampleBuccal(const Crown& c, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    constexpr double kHalfAngle = 70.0 * std::numbers::pi / 180.0;
    // From 1 mm above the crest (z = 0; the crown top is kCrownTopZ above it) to the bevel.
    const double lo = kCrownTopZ - 1.0, hi = Crown::kBevelHeight;  // depth below the top
    const double depth = lo + (hi - lo) * u(rng);
    const double angle = kHalfAngle * (2.0 * u(rng) - 1.0);
    const Eigen::Vector3d radial = c.radial(angle);
    return {c.top - depth * c.axis + c.r * radial, radial};
}

void checkOptions(const TraceSimulationOptions& o) {
    if (o.teeth.empty()) fail("teeth", "at least one tooth is needed");
    if (o.points_per_tooth < 1 || o.points_per_tooth > 100000) {
        fail("points_per_tooth", "expected 1 .. 100000, got " + std::to_string(o.points_per_tooth));
    }
    if (!(o.noise_mm >= 0.0 && o.noise_mm <= 10.0)) fail("noise_mm", "expected 0 .. 10 mm");
    if (!(o.outlier_fraction >= 0.0 && o.outlier_fraction <= 0.5)) fail("outlier_fraction", "expected 0 .. 0.5");
    if (!(o.landmark_noise_mm >= 0.0 && o.landmark_noise_mm <= 10.0)) fail("landmark_noise_mm", "expected 0 .. 10 mm");
    if (!o.reference_to_image.matrix().allFinite()) fail("reference_to_image", "must be finite");
}

}  // namespace

SimulatedTrace simulateTrace(const PhantomTruth& truth, const TraceSimulationOptions& options) {
    checkOptions(options);
    const Arch arch;
    std::mt19937_64 rng(options.seed * 0x9E3779B97F4A7C15ULL + 0x7472616365ULL);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto noise = [&](double sigma) -> Eigen::Vector3d {
        const double x = gauss(rng), y = gauss(rng), z = gauss(rng);
        return {sigma * x, sigma * y, sigma * z};
    };

    SimulatedTrace out;
    out.reference_to_image = options.reference_to_image;
    const Eigen::Isometry3d image_to_reference = options.reference_to_image.inverse();
    for (const int fdi : options.teeth) {
        const Crown crown(findTooth(truth, fdi, "teeth"), arch);
        for (int k = 0; k < options.points_per_tooth; ++k) {
            const double face = options.flat ? 0.0 : u(rng);
            const Sample s = options.flat  ? sampleDisc(crown, rng, 0.6)
                             : face < 0.35 ? sampleDisc(crown, rng, 1.0)
                             : face < 0.5 ? sampleBevel(crown, rng)
                                          : sampleBuccal(crown, rng);
            const bool outlier = u(rng) < options.outlier_fraction;
            Eigen::Vector3d p = s.p + noise(options.noise_mm);
            if (outlier) p += (1.5 + 3.5 * u(rng)) * s.n;
            out.points_reference.push_back(image_to_reference * p);
            out.surface_image.push_back(s.p);
            out.normal_image.push_back(s.n);
            out.tooth_fdi.push_back(fdi);
            out.outlier.push_back(outlier);
        }
    }
    for (const int fdi : options.landmark_teeth) {
        const Tooth& t = findTooth(truth, fdi, "landmark_teeth");
        out.landmarks_image.push_back(t.crown_mm);
        out.landmarks_reference.push_back(image_to_reference * (t.crown_mm + noise(options.landmark_noise_mm)));
    }
    return out;
}

Eigen::Isometry3d randomPose(std::uint64_t seed, double max_translation_mm) {
    std::mt19937_64 rng(seed * 0xD1B54A32D192ED03ULL + 0x706f7365ULL);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
    q.normalize();
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = q.toRotationMatrix();
    t.translation() = max_translation_mm * Eigen::Vector3d(u(rng), u(rng), u(rng));
    return t;
}

}  // namespace trident::phantom
