// Implant segmentation, axis and end fit in the post-op scan (see implant.hpp).
#include "trident/postop_evaluation/implant.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "trident/deviation/deviation.hpp"
#include "trident/postop_evaluation/refusal.hpp"
#include "volume_ops.hpp"

namespace trident::postop_evaluation {
namespace {

double segmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const Eigen::Vector3d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (p - (a + t * ab)).norm();
}

struct Component {
    std::vector<std::size_t> voxels;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

// 26-connected components of the metal voxels within the search capsule around the planned segment.
std::vector<Component> metalComponents(const Volume& v, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const ImplantOptions& o) {
    const Eigen::Vector3i dims = v.dims;
    const auto index = [&](int i, int j, int k) {
        return static_cast<std::size_t>(i) + static_cast<std::size_t>(dims.x()) *
                                                 (static_cast<std::size_t>(j) + static_cast<std::size_t>(dims.y()) *
                                                                                    static_cast<std::size_t>(k));
    };
    // Index box of the capsule.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (int c = 0; c < 16; ++c) {
        const Eigen::Vector3d e = ((c & 8) ? b : a) + o.search_radius_mm * Eigen::Vector3d((c & 1) ? 1 : -1, (c & 2) ? 1 : -1, (c & 4) ? 1 : -1);
        const Eigen::Vector3d f = detail::toIndex(v, e);
        lo = lo.cwiseMin(f);
        hi = hi.cwiseMax(f);
    }
    Eigen::Vector3i i0, i1;
    for (int d = 0; d < 3; ++d) {
        i0[d] = std::max(0, static_cast<int>(std::floor(lo[d])));
        i1[d] = std::min(dims[d] - 1, static_cast<int>(std::ceil(hi[d])));
    }
    std::vector<unsigned char> state(v.voxels.size(), 0);  // 1 candidate, 2 visited
    for (int k = i0.z(); k <= i1.z(); ++k)
        for (int j = i0.y(); j <= i1.y(); ++j)
            for (int i = i0.x(); i <= i1.x(); ++i) {
                const std::size_t idx = index(i, j, k);
                if (v.voxels[idx] >= o.metal_hu &&
                    segmentDistance(detail::toPoint(v, Eigen::Vector3d(i, j, k)), a, b) <= o.search_radius_mm) {
                    state[idx] = 1;
                }
            }
    std::vector<Component> out;
    std::vector<Eigen::Vector3i> stack;
    for (int k = i0.z(); k <= i1.z(); ++k)
        for (int j = i0.y(); j <= i1.y(); ++j)
            for (int i = i0.x(); i <= i1.x(); ++i) {
                if (state[index(i, j, k)] != 1) continue;
                Component comp;
                stack.assign(1, Eigen::Vector3i(i, j, k));
                state[index(i, j, k)] = 2;
                while (!stack.empty()) {
                    const Eigen::Vector3i p = stack.back();
                    stack.pop_back();
                    comp.voxels.push_back(index(p.x(), p.y(), p.z()));
                    comp.centroid += detail::toPoint(v, p.cast<double>());
                    for (int dz = -1; dz <= 1; ++dz)
                        for (int dy = -1; dy <= 1; ++dy)
                            for (int dx = -1; dx <= 1; ++dx) {
                                const Eigen::Vector3i q = p + Eigen::Vector3i(dx, dy, dz);
                                if ((q.array() < i0.array()).any() || (q.array() > i1.array()).any()) continue;
                                const std::size_t qi = index(q.x(), q.y(), q.z());
                                if (state[qi] == 1) {
                                    state[qi] = 2;
                                    stack.push_back(q);
                                }
                            }
                }
                comp.centroid /= static_cast<double>(comp.voxels.size());
                out.push_back(std::move(comp));
            }
    return out;
}

Eigen::Vector3d voxelPoint(const Volume& v, std::size_t idx) {
    const auto nx = static_cast<std::size_t>(v.dims.x()), ny = static_cast<std::size_t>(v.dims.y());
    return detail::toPoint(v, Eigen::Vector3d(static_cast<double>(idx % nx), static_cast<double>((idx / nx) % ny),
                                              static_cast<double>(idx / (nx * ny))));
}

struct Axis {
    Eigen::Vector3d point, dir;  // dir unit, entry -> apex
};

Axis weightedPca(const Volume& v, const Component& c, double metal_hu, const Eigen::Vector3d& plan_dir) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double wsum = 0.0;
    for (const auto idx : c.voxels) {
        const double w = v.voxels[idx] - metal_hu + 1.0;
        mean += w * voxelPoint(v, idx);
        wsum += w;
    }
    mean /= wsum;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto idx : c.voxels) {
        const Eigen::Vector3d d = voxelPoint(v, idx) - mean;
        scatter += (v.voxels[idx] - metal_hu + 1.0) * d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    Eigen::Vector3d dir = eig.eigenvectors().col(2);
    if (dir.dot(plan_dir) < 0.0) dir = -dir;
    return {mean, dir};
}

// Two unit vectors completing `dir` to an orthonormal frame.
std::pair<Eigen::Vector3d, Eigen::Vector3d> across(const Eigen::Vector3d& dir) {
    const Eigen::Vector3d seed = std::abs(dir.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d u = dir.cross(seed).normalized();
    return {u, dir.cross(u)};
}

// Half-maximum crossing going from index `from` towards `to` in `values` (samples `step` apart):
// the first sample below (inside + outside) / 2, interpolated; returns the distance from `from`.
double halfCrossing(const std::vector<double>& values, std::size_t from, bool forward, double inside, double outside,
                    double step) {
    const double half = 0.5 * (inside + outside);
    const double sign = inside > outside ? 1.0 : -1.0;
    std::size_t i = from;
    while (true) {
        const std::size_t next = forward ? i + 1 : i - 1;
        if ((forward && next >= values.size()) || (!forward && i == 0)) return std::abs(static_cast<double>(i) - static_cast<double>(from)) * step;
        if (sign * (values[next] - half) <= 0.0) {
            const double f = (values[i] - half) / (values[i] - values[next]);
            return (std::abs(static_cast<double>(i) - static_cast<double>(from)) + f) * step;
        }
        i = next;
    }
}

double median(std::vector<double> x) {
    std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
    return x[x.size() / 2];
}

struct RadialFit {
    Axis axis;
    double mean_radius = 0.0;
    double rms = 0.0;
};

// Step 3 of implant.hpp: crossing radii on rays across the axis, station centres, line through them.
RadialFit refineAxis(const Volume& v, const Axis& axis, double t0, double t1, double radius, double step) {
    constexpr int kRays = 16;
    const auto [u, w] = across(axis.dir);
    std::vector<Eigen::Vector3d> centres;
    std::vector<double> residuals;
    double rsum = 0.0;
    const int n = static_cast<int>((radius + 2.0) / step) + 1;
    for (double t = t0 + 1.0; t <= t1 - 1.0 + 1e-9; t += 1.0) {
        const Eigen::Vector3d c = axis.point + t * axis.dir;
        double inside = 0.0;
        for (double r = 0.0; r <= 0.5 * radius; r += step) inside += detail::sample(v, c + r * u);
        inside /= std::floor(0.5 * radius / step) + 1.0;
        Eigen::Vector3d offset = Eigen::Vector3d::Zero();
        for (int k = 0; k < kRays; ++k) {
            const double phi = 2.0 * std::numbers::pi * k / kRays;
            const Eigen::Vector3d dir = std::cos(phi) * u + std::sin(phi) * w;
            std::vector<double> prof(static_cast<std::size_t>(n));
            for (int s = 0; s < n; ++s) prof[static_cast<std::size_t>(s)] = detail::sample(v, c + s * step * dir);
            double outside = 0.0;
            int m = 0;
            for (int s = static_cast<int>((radius + 1.0) / step); s < n; ++s, ++m) outside += prof[static_cast<std::size_t>(s)];
            outside /= std::max(1, m);
            const double r = halfCrossing(prof, 0, true, inside, outside, step);
            residuals.push_back(r - radius);
            rsum += r;
            offset += r * dir;
        }
        centres.push_back(c + (2.0 / kRays) * offset);
    }
    RadialFit fit;
    fit.axis = axis;
    if (centres.size() >= 2) {
        const deviation::LineFit line = deviation::fitLine(centres);
        fit.axis.point = line.centroid;
        fit.axis.dir = line.direction.dot(axis.dir) < 0.0 ? -line.direction : line.direction;
    }
    double ss = 0.0;
    for (double r : residuals) ss += r * r;
    fit.rms = residuals.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(residuals.size()));
    fit.mean_radius = residuals.empty() ? radius : rsum / static_cast<double>(residuals.size());
    return fit;
}

// Step 4: the two ends along the axis, as signed positions t (mm) from axis.point.
std::pair<double, double> fitEnds(const Volume& v, const Axis& axis, double length, double radius, double step) {
    const auto [u, w] = across(axis.dir);
    const double reach = 0.5 * length + 5.0;
    const int n = static_cast<int>(2.0 * reach / step) + 1;
    std::vector<double> prof(static_cast<std::size_t>(n));
    for (int s = 0; s < n; ++s) {
        const Eigen::Vector3d c = axis.point + (-reach + s * step) * axis.dir;
        double sum = detail::sample(v, c);
        for (int k = 0; k < 6; ++k) {
            const double phi = std::numbers::pi * k / 3.0;
            sum += detail::sample(v, c + 0.5 * radius * (std::cos(phi) * u + std::sin(phi) * w));
        }
        prof[static_cast<std::size_t>(s)] = sum / 7.0;
    }
    const auto at = [&](double t) { return static_cast<std::size_t>(std::clamp(std::lround((t + reach) / step), 0L, static_cast<long>(n - 1))); };
    const auto mean = [&](double ta, double tb) {
        double sum = 0.0;
        int m = 0;
        for (std::size_t i = at(ta); i <= at(tb); ++i, ++m) sum += prof[i];
        return sum / std::max(1, m);
    };
    const double half = 0.5 * length;
    std::vector<double> middle(prof.begin() + static_cast<std::ptrdiff_t>(at(-half + 1.5)),
                               prof.begin() + static_cast<std::ptrdiff_t>(at(half - 1.5)) + 1);
    const double plateau = median(middle);
    const std::size_t centre = at(0.0);
    const double lo = halfCrossing(prof, centre, false, plateau, mean(-half - 4.0, -half - 2.0), step);
    const double hi = halfCrossing(prof, centre, true, plateau, mean(half + 2.0, half + 4.0), step);
    const double tc = -reach + static_cast<double>(centre) * step;
    return {tc - lo, tc + hi};
}

}  // namespace

FoundImplant findImplant(const Volume& postop, const Eigen::Vector3d& planned_entry_mm,
                         const Eigen::Vector3d& planned_apex_mm, const ImplantSpec& spec, const ImplantOptions& o) {
    if (postop.dims.minCoeff() < 2 || postop.voxels.size() != static_cast<std::size_t>(postop.dims.prod())) {
        throw EvaluationRefused(RefusalReason::INVALID_INPUT, "The post-op volume is empty or malformed.");
    }
    if (!(spec.diameter_mm > 0.0)) {
        throw EvaluationRefused(RefusalReason::INVALID_INPUT, "The plan's implant has no diameter; the implant cannot be fitted without it.");
    }
    if (!planned_entry_mm.allFinite() || !planned_apex_mm.allFinite() || (planned_apex_mm - planned_entry_mm).norm() < 1.0) {
        throw EvaluationRefused(RefusalReason::INVALID_INPUT, "The planned entry and apex must be finite and at least 1 mm apart.");
    }
    const double length = spec.length_mm > 0.0 ? spec.length_mm : (planned_apex_mm - planned_entry_mm).norm();
    const double radius = 0.5 * spec.diameter_mm;
    const Eigen::Vector3d plan_dir = (planned_apex_mm - planned_entry_mm).normalized();

    const std::vector<Component> comps = metalComponents(postop, planned_entry_mm, planned_apex_mm, o);
    const Component* best = nullptr;
    double best_d = 1e300;
    for (const auto& c : comps) {
        if (static_cast<int>(c.voxels.size()) < o.min_voxels) continue;
        const double d = segmentDistance(c.centroid, planned_entry_mm, planned_apex_mm);
        if (d < best_d) best_d = d, best = &c;
    }
    if (best == nullptr) {
        throw EvaluationRefused(RefusalReason::IMPLANT_NOT_FOUND,
               "No implant was found within " + detail::num(o.search_radius_mm) + " mm of the planned axis: no group of at least " +
                   std::to_string(o.min_voxels) + " voxels at or above " + detail::num(o.metal_hu) + " HU.");
    }

    Axis axis = weightedPca(postop, *best, o.metal_hu, plan_dir);
    RadialFit fit;
    double t0 = -0.5 * length, t1 = 0.5 * length;
    const double step = std::min(o.profile_step_mm, 0.25 * postop.spacing.minCoeff());
    for (int pass = 0; pass < 2; ++pass) {
        const auto ends = fitEnds(postop, axis, length, radius, step);
        t0 = ends.first, t1 = ends.second;
        if (t1 - t0 < 2.5) break;  // too short to refine; judged below
        fit = refineAxis(postop, axis, t0, t1, radius, step);
        // Keep the axis centre where the ends put it.
        const Eigen::Vector3d mid = axis.point + 0.5 * (t0 + t1) * axis.dir;
        axis.dir = fit.axis.dir;
        axis.point = fit.axis.point + (mid - fit.axis.point).dot(axis.dir) * axis.dir;
    }
    const auto ends = fitEnds(postop, axis, length, radius, step);
    FoundImplant out;
    out.entry_mm = axis.point + ends.first * axis.dir;
    out.apex_mm = axis.point + ends.second * axis.dir;
    out.length_mm = ends.second - ends.first;
    out.diameter_mm = fit.mean_radius > 0.0 ? 2.0 * fit.mean_radius : 0.0;
    out.voxels = static_cast<int>(best->voxels.size());
    out.fit_rms_mm = fit.rms;
    out.distance_to_plan_mm = best_d;
    if (std::abs(out.length_mm - length) > o.length_tolerance_mm) {
        throw EvaluationRefused(RefusalReason::NOT_AN_IMPLANT,
               "The metal found near the plan is " + detail::num(out.length_mm) + " mm long, not the implant's " +
                   detail::num(length) + " mm (tolerance " + detail::num(o.length_tolerance_mm) + " mm).");
    }
    if (std::abs(out.diameter_mm - spec.diameter_mm) > o.diameter_tolerance_mm) {
        throw EvaluationRefused(RefusalReason::NOT_AN_IMPLANT,
               "The metal found near the plan is " + detail::num(out.diameter_mm) + " mm wide, not the implant's " +
                   detail::num(spec.diameter_mm) + " mm (tolerance " + detail::num(o.diameter_tolerance_mm) + " mm).");
    }
    return out;
}

}  // namespace trident::postop_evaluation
