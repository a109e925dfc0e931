// Trace registration: input checks, coarse landmark fit, trimmed point-to-plane ICP, figures and
// limits (see trace.hpp for the method and the order of the refusals).
#include "trident/surface_registration/trace.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <optional>
#include <unordered_map>

#include "trident/registration/refusal.hpp"

namespace trident::surface_registration {
namespace {

using registration::formatNumber;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

[[noreturn]] void refuse(TraceRefusalReason reason, const std::string& message, TraceFit fit = {}) {
    throw TraceRefused(reason, message, std::move(fit));
}

std::string point(const Eigen::Vector3d& p) { return registration::formatPoint(p.x(), p.y(), p.z()); }

void checkOptions(const TraceOptions& o) {
    const auto bad = [](const std::string& field, const std::string& expected, double got) {
        refuse(TraceRefusalReason::INVALID_INPUT,
               "trace option " + field + " must be " + expected + ", got " + formatNumber(got));
    };
    if (!(o.trim_fraction >= 0.5 && o.trim_fraction <= 1.0)) bad("trim_fraction", "within 0.5 .. 1", o.trim_fraction);
    if (!(o.gate_mm > 0.0 && std::isfinite(o.gate_mm))) bad("gate_mm", "positive", o.gate_mm);
    if (!(o.coarse_gate_mm >= o.gate_mm && std::isfinite(o.coarse_gate_mm))) {
        bad("coarse_gate_mm", "at least gate_mm", o.coarse_gate_mm);
    }
    if (!(o.max_normal_angle_deg > 0.0 && o.max_normal_angle_deg <= 90.0)) {
        bad("max_normal_angle_deg", "within 0 .. 90", o.max_normal_angle_deg);
    }
    if (o.normal_neighbours != 0 && o.normal_neighbours < 5) bad("normal_neighbours", "0 or at least 5", o.normal_neighbours);
    if (!(o.tip_radius_mm >= 0.0 && o.tip_radius_mm <= 5.0)) bad("tip_radius_mm", "within 0 .. 5", o.tip_radius_mm);
    if (o.max_iterations < 1) bad("max_iterations", "at least 1", o.max_iterations);
    if (!(o.convergence_mm > 0.0 && std::isfinite(o.convergence_mm))) bad("convergence_mm", "positive", o.convergence_mm);
    if (o.min_points < 10) bad("min_points", "at least 10", o.min_points);
    if (!(o.duplicate_mm >= 0.0 && o.duplicate_mm <= 1.0)) bad("duplicate_mm", "within 0 .. 1", o.duplicate_mm);
    if (!(o.max_duplicate_fraction >= 0.0 && o.max_duplicate_fraction <= 1.0)) {
        bad("max_duplicate_fraction", "within 0 .. 1", o.max_duplicate_fraction);
    }
    if (!(o.min_landmark_spread_mm > 0.0)) bad("min_landmark_spread_mm", "positive", o.min_landmark_spread_mm);
    if (!(o.max_landmark_error_mm > 0.0)) bad("max_landmark_error_mm", "positive", o.max_landmark_error_mm);
    if (o.min_teeth < 1) bad("min_teeth", "at least 1", o.min_teeth);
    if (o.min_points_per_tooth < 1) bad("min_points_per_tooth", "at least 1", o.min_points_per_tooth);
    if (!(o.min_conditioning >= 0.0 && o.min_conditioning < 1.0)) bad("min_conditioning", "within 0 .. 1", o.min_conditioning);
    if (!(o.max_surface_rms_mm > 0.0)) bad("max_surface_rms_mm", "positive", o.max_surface_rms_mm);
    if (!(o.max_rejected_fraction >= 0.0 && o.max_rejected_fraction <= 1.0)) {
        bad("max_rejected_fraction", "within 0 .. 1", o.max_rejected_fraction);
    }
}

void checkFinite(const std::vector<Eigen::Vector3d>& points, const std::string& what) {
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (!points[i].allFinite()) {
            refuse(TraceRefusalReason::NON_FINITE_INPUT,
                   what + " " + std::to_string(i + 1) + " has a NaN or infinite coordinate");
        }
    }
}

// Points within tol of an earlier kept point are dropped (a spatial hash of cell tol).
std::vector<Eigen::Vector3d> dropDuplicates(const std::vector<Eigen::Vector3d>& points, double tol) {
    using Key = Eigen::Matrix<std::int64_t, 3, 1>;
    const double cell = std::max(tol, 1e-6);
    struct KeyHash {
        std::size_t operator()(const Key& k) const noexcept {
            return static_cast<std::size_t>(k.x()) * 73856093u ^ static_cast<std::size_t>(k.y()) * 19349663u ^
                   static_cast<std::size_t>(k.z()) * 83492791u;
        }
    };
    const auto keyOf = [cell](const Eigen::Vector3d& p) {
        Key k;
        for (int d = 0; d < 3; ++d) k[d] = static_cast<std::int64_t>(std::clamp(std::floor(p[d] / cell), -1e15, 1e15));
        return k;
    };
    std::unordered_multimap<Key, std::size_t, KeyHash> grid;
    std::vector<Eigen::Vector3d> kept;
    for (const auto& p : points) {
        const Key key = keyOf(p);
        bool dup = false;
        for (int dz = -1; dz <= 1 && !dup; ++dz)
            for (int dy = -1; dy <= 1 && !dup; ++dy)
                for (int dx = -1; dx <= 1 && !dup; ++dx) {
                    const auto range = grid.equal_range(key + Key(dx, dy, dz));
                    for (auto it = range.first; it != range.second; ++it) {
                        if ((kept[it->second] - p).norm() <= tol) {
                            dup = true;
                            break;
                        }
                    }
                }
        if (dup) continue;
        grid.emplace(key, kept.size());
        kept.push_back(p);
    }
    return kept;
}

// RMS distance of the points from their best line: sqrt of the two smallest scatter eigenvalues.
double lineSpread(const std::vector<Eigen::Vector3d>& p) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& x : p) mean += x;
    mean /= static_cast<double>(p.size());
    Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
    for (const auto& x : p) s += (x - mean) * (x - mean).transpose();
    s /= static_cast<double>(p.size());
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(s).eigenvalues();
    return std::sqrt(std::max(0.0, ev[0] + ev[1]));
}

void checkLandmarks(const TraceLandmarks& lm, const TraceOptions& o) {
    const std::size_t n = lm.image_mm.size();
    if (n < 3 || lm.tracker_mm.size() < 3 || lm.tracker_mm.size() != n) {
        refuse(TraceRefusalReason::TOO_FEW_LANDMARKS,
               "the coarse start needs at least 3 landmarks paired by index, got " + std::to_string(n) +
                   " in the image and " + std::to_string(lm.tracker_mm.size()) + " touched in the reference frame");
    }
    for (const auto* set : {&lm.image_mm, &lm.tracker_mm}) {
        const std::string name = set == &lm.image_mm ? "image" : "tracker";
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = i + 1; j < n; ++j) {
                if (((*set)[i] - (*set)[j]).norm() < 1.0) {
                    refuse(TraceRefusalReason::DUPLICATE_POINTS,
                           name + " landmarks " + std::to_string(i + 1) + " and " + std::to_string(j + 1) + " are " +
                               formatNumber(((*set)[i] - (*set)[j]).norm()) +
                               " mm apart, closer than 1 mm: touch distinct landmarks");
                }
            }
        const double spread = lineSpread(*set);
        if (spread < o.min_landmark_spread_mm) {
            refuse(TraceRefusalReason::COLLINEAR_LANDMARKS,
                   "the " + std::to_string(n) + " " + name + " landmarks are collinear (RMS distance from their " +
                       "common line " + formatNumber(spread) + " mm, at least " +
                       formatNumber(o.min_landmark_spread_mm) +
                       " mm needed): choose landmarks on both sides of the arch");
        }
    }
}

// Unit normal (sign unknown) of each point from its neighbourhood; nullopt where not planar.
std::vector<std::optional<Eigen::Vector3d>> traceNormals(const std::vector<Eigen::Vector3d>& p, int k) {
    std::vector<std::optional<Eigen::Vector3d>> out(p.size());
    if (k == 0) return out;
    constexpr double kRadius2 = 9.0;  // 3 mm
    std::vector<std::pair<double, std::size_t>> d;
    for (std::size_t i = 0; i < p.size(); ++i) {
        d.clear();
        for (std::size_t j = 0; j < p.size(); ++j) {
            const double d2 = (p[j] - p[i]).squaredNorm();
            if (d2 <= kRadius2) d.emplace_back(d2, j);
        }
        if (d.size() < 6) continue;
        const std::size_t m = std::min(d.size(), static_cast<std::size_t>(k) + 1);
        std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(m), d.end());
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (std::size_t a = 0; a < m; ++a) mean += p[d[a].second];
        mean /= static_cast<double>(m);
        Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
        for (std::size_t a = 0; a < m; ++a) s += (p[d[a].second] - mean) * (p[d[a].second] - mean).transpose();
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(s);
        if (es.eigenvalues()[0] < 0.25 * es.eigenvalues()[1]) out[i] = es.eigenvectors().col(0);
    }
    return out;
}

struct Match {
    std::size_t index = 0;
    Eigen::Vector3d y, q, n;
    double distance = 0.0;
    double residual = 0.0;
    int component = -1;
};

// Candidates under T (gate and normal test), the trim_fraction * N closest of them.
std::vector<Match> correspond(const EnamelSurface& surface, const std::vector<Eigen::Vector3d>& p,
                              const std::vector<std::optional<Eigen::Vector3d>>& normals, const Eigen::Isometry3d& t,
                              double gate, const TraceOptions& o) {
    const double cos_max = std::cos(o.max_normal_angle_deg * std::numbers::pi / 180.0);
    std::vector<Match> m;
    m.reserve(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        Match x;
        x.index = i;
        x.y = t * p[i];
        const ClosestPoint c = surface.closest(x.y);
        if (c.distance_mm > gate) continue;
        if (normals[i] && std::abs((t.linear() * *normals[i]).dot(c.normal)) < cos_max) continue;
        x.q = c.point;
        x.n = c.normal;
        x.distance = c.distance_mm;
        x.residual = x.n.dot(x.y - x.q) - o.tip_radius_mm;
        x.component = c.component;
        m.push_back(x);
    }
    const auto keep = std::min(m.size(), static_cast<std::size_t>(std::ceil(o.trim_fraction * static_cast<double>(p.size()))));
    std::nth_element(m.begin(), m.begin() + static_cast<std::ptrdiff_t>(keep == 0 ? 0 : keep - 1), m.end(),
                     [](const Match& a, const Match& b) { return std::abs(a.residual) < std::abs(b.residual); });
    m.resize(keep);
    return m;
}

struct Linearised {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double lever = 1.0;
    Mat6 jtj = Mat6::Zero();
    Vec6 jtr = Vec6::Zero();
    double sum_r2 = 0.0;
};

Linearised linearise(const std::vector<Match>& m) {
    Linearised l;
    for (const auto& x : m) l.c += x.y;
    l.c /= static_cast<double>(m.size());
    double r2 = 0.0;
    for (const auto& x : m) r2 += (x.y - l.c).squaredNorm();
    l.lever = std::max(1.0, std::sqrt(r2 / static_cast<double>(m.size())));
    for (const auto& x : m) {
        Vec6 j;
        j.head<3>() = (x.y - l.c).cross(x.n) / l.lever;
        j.tail<3>() = x.n;
        l.jtj += j * j.transpose();
        l.jtr += j * x.residual;
        l.sum_r2 += x.residual * x.residual;
    }
    return l;
}

// The Gauss-Newton step, solved in the eigenbasis of J^T J over the directions with an eigenvalue
// above kStepCut of the largest: a direction the trace does not constrain gets no motion (it
// would otherwise drift on noise until the points reach a rim).
constexpr double kStepCut = 1e-4;
Vec6 solveStep(const Linearised& l) {
    const Eigen::SelfAdjointEigenSolver<Mat6> es(l.jtj);
    const double largest = es.eigenvalues()[5];
    Vec6 x = Vec6::Zero();
    if (!(largest > 0.0)) return x;
    for (int k = 0; k < 6; ++k) {
        const double lambda = es.eigenvalues()[k];
        if (lambda > kStepCut * largest) x -= es.eigenvectors().col(k) * (es.eigenvectors().col(k).dot(l.jtr) / lambda);
    }
    return x;
}

// The step x = [L w; dt] applied to T: T <- Trans(c + dt) Rot(w) Trans(-c) T.
Eigen::Isometry3d applyStep(const Eigen::Isometry3d& t, const Vec6& x, const Linearised& l) {
    const Eigen::Vector3d w = x.head<3>() / l.lever;
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    if (w.norm() > 0.0) step.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    step.translation() = l.c + x.tail<3>() - step.linear() * l.c;
    Eigen::Isometry3d out = step * t;
    // Re-orthonormalise against drift over many steps.
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(out.linear(), Eigen::ComputeFullU | Eigen::ComputeFullV);
    out.linear() = svd.matrixU() * svd.matrixV().transpose();
    return out;
}

std::string describeDirection(const Vec6& v, const Linearised& l) {
    const Eigen::Vector3d rot = v.head<3>(), tr = v.tail<3>();
    if (rot.norm() > tr.norm()) {
        const Eigen::Vector3d w = rot / l.lever;
        const Eigen::Vector3d through = l.c + w.cross(tr) / w.squaredNorm();
        return "rotation about the axis " + point(rot.normalized()) + " through " + point(through) + " mm";
    }
    return "translation along " + point(tr.normalized());
}

}  // namespace

TraceResult registerTrace(const EnamelSurface& surface, const std::vector<Eigen::Vector3d>& trace_tracker,
                          const TraceLandmarks& landmarks, const std::vector<Eigen::Vector3d>& targets,
                          const TraceOptions& o) {
    // 1. Input checks.
    checkOptions(o);
    if (surface.triangles().empty()) refuse(TraceRefusalReason::INVALID_INPUT, "the enamel surface is empty");
    checkFinite(trace_tracker, "trace point");
    checkFinite(landmarks.image_mm, "image landmark");
    checkFinite(landmarks.tracker_mm, "tracker landmark");
    checkFinite(targets, "target");
    TraceFit fit;
    fit.points_total = static_cast<int>(trace_tracker.size());
    const std::vector<Eigen::Vector3d> p = dropDuplicates(trace_tracker, o.duplicate_mm);
    fit.points_duplicate = fit.points_total - static_cast<int>(p.size());
    if (fit.points_total > 0 &&
        static_cast<double>(fit.points_duplicate) > o.max_duplicate_fraction * static_cast<double>(fit.points_total)) {
        refuse(TraceRefusalReason::DUPLICATE_POINTS,
               std::to_string(fit.points_duplicate) + " of the " + std::to_string(fit.points_total) +
                   " trace points repeat an earlier one (within " + formatNumber(o.duplicate_mm) +
                   " mm; at most " + formatNumber(100.0 * o.max_duplicate_fraction) +
                   " % allowed): the tracker stream may have frozen; trace again",
               fit);
    }
    if (static_cast<int>(p.size()) < o.min_points) {
        refuse(TraceRefusalReason::TOO_FEW_POINTS,
               "the trace has " + std::to_string(p.size()) + " points" +
                   (fit.points_duplicate > 0 ? " (after dropping " + std::to_string(fit.points_duplicate) + " duplicates)"
                                             : std::string()) +
                   ", at least " + std::to_string(o.min_points) +
                   " are needed: trace the occlusal and buccal surfaces of at least " + std::to_string(o.min_teeth) +
                   " teeth",
               fit);
    }
    if (fit.points_duplicate > 0) {
        fit.warnings.push_back(std::to_string(fit.points_duplicate) + " repeated trace points were dropped");
    }
    checkLandmarks(landmarks, o);

    // 2. Coarse start.
    const std::size_t nl = landmarks.image_mm.size();
    Eigen::Matrix3Xd src(3, nl), dst(3, nl);
    for (std::size_t i = 0; i < nl; ++i) {
        src.col(static_cast<Eigen::Index>(i)) = landmarks.tracker_mm[i];
        dst.col(static_cast<Eigen::Index>(i)) = landmarks.image_mm[i];
    }
    Eigen::Isometry3d t(Eigen::Matrix4d(Eigen::umeyama(src, dst, false)));

    // 3. Trace normals.
    const auto normals = traceNormals(p, o.normal_neighbours);

    // 4. ICP.
    double gate = o.coarse_gate_mm;
    bool fine = o.gate_mm >= o.coarse_gate_mm;
    double last_step = std::numeric_limits<double>::infinity();
    for (fit.iterations = 1; fit.iterations <= o.max_iterations; ++fit.iterations) {
        const std::vector<Match> m = correspond(surface, p, normals, t, gate, o);
        if (m.size() < 7) break;
        const Linearised l = linearise(m);
        const Vec6 x = solveStep(l);
        t = applyStep(t, x, l);
        last_step = x.head<3>().norm() + x.tail<3>().norm();
        if (last_step < o.convergence_mm) {
            if (fine) {
                fit.converged = true;
                break;
            }
            fine = true;
            gate = o.gate_mm;
        }
    }
    fit.iterations = std::min(fit.iterations, o.max_iterations);

    // 5. Figures at the final transform.
    const std::vector<Match> m = correspond(surface, p, normals, t, o.gate_mm, o);
    fit.points_used = static_cast<int>(m.size());
    fit.points_rejected = static_cast<int>(p.size()) - fit.points_used;
    for (std::size_t k = 0; k < nl; ++k) fit.landmark_error_mm.push_back((t * landmarks.tracker_mm[k] - landmarks.image_mm[k]).norm());
    if (!fit.converged) {
        refuse(TraceRefusalReason::NOT_CONVERGED,
               "the surface fit did not converge within " + std::to_string(o.max_iterations) + " iterations (" +
                   (std::isfinite(last_step) ? "last step " + formatNumber(last_step) + " mm"
                                             : std::string("too few points matched the surface")) +
                   "): check the landmarks and trace again",
               fit);
    }
    if (m.size() < 7) {
        refuse(TraceRefusalReason::TOO_MANY_REJECTED,
               "only " + std::to_string(m.size()) + " trace points lie within " + formatNumber(o.gate_mm) +
                   " mm of the enamel surface: check the landmarks and trace again",
               fit);
    }
    const Linearised l = linearise(m);
    fit.surface_rms_mm = std::sqrt(l.sum_r2 / static_cast<double>(m.size()));
    const Eigen::SelfAdjointEigenSolver<Mat6> es(l.jtj);
    fit.conditioning.eigenvalues = es.eigenvalues();
    const double largest = es.eigenvalues()[5];
    fit.conditioning.ratio = largest > 0.0 ? std::max(0.0, es.eigenvalues()[0]) / largest : 0.0;
    for (int k = 0; k < 6; ++k) {
        if (largest > 0.0 && es.eigenvalues()[k] / largest < o.min_conditioning) {
            fit.conditioning.weak_directions.push_back(describeDirection(es.eigenvectors().col(k), l));
        }
    }
    std::map<int, int> per_tooth;
    for (const auto& x : m) ++per_tooth[x.component];
    for (const auto& [component, count] : per_tooth) {
        fit.teeth.push_back({component, count});
        if (count >= o.min_points_per_tooth) ++fit.teeth_traced;
    }
    std::sort(fit.teeth.begin(), fit.teeth.end(), [](const ToothUse& a, const ToothUse& b) { return a.points > b.points; });

    // 6. Limits.
    const double rejected_fraction = static_cast<double>(fit.points_rejected) / static_cast<double>(p.size());
    if (rejected_fraction > o.max_rejected_fraction) {
        refuse(TraceRefusalReason::TOO_MANY_REJECTED,
               std::to_string(fit.points_rejected) + " of " + std::to_string(p.size()) + " trace points (" +
                   formatNumber(100.0 * rejected_fraction) + " %, at most " +
                   formatNumber(100.0 * o.max_rejected_fraction) + " % allowed) do not lie on the enamel surface within " +
                   formatNumber(o.gate_mm) + " mm or disagree with its normal: check the landmarks, keep the pointer " +
                   "on the enamel and trace again",
               fit);
    }
    if (fit.surface_rms_mm > o.max_surface_rms_mm) {
        refuse(TraceRefusalReason::POOR_FIT,
               "the trace fits the enamel surface with an RMS distance of " + formatNumber(fit.surface_rms_mm) +
                   " mm over " + std::to_string(fit.points_used) + " points (limit max_surface_rms_mm " +
                   formatNumber(o.max_surface_rms_mm) + "): check the landmarks and trace again",
               fit);
    }
    if (fit.teeth_traced < o.min_teeth) {
        refuse(TraceRefusalReason::TOO_FEW_TEETH,
               "the used trace points lie on " + std::to_string(fit.teeth_traced) + " tooth" +
                   (fit.teeth_traced == 1 ? "" : "s") + " (with at least " + std::to_string(o.min_points_per_tooth) +
                   " points each), at least " + std::to_string(o.min_teeth) +
                   " are needed: trace the occlusal and buccal surfaces of more teeth around the site",
               fit);
    }
    if (fit.conditioning.ratio < o.min_conditioning) {
        std::string dirs;
        for (std::size_t k = 0; k < fit.conditioning.weak_directions.size(); ++k) {
            dirs += (k == 0 ? "" : k + 1 == fit.conditioning.weak_directions.size() ? " and " : ", ") +
                    fit.conditioning.weak_directions[k];
        }
        refuse(TraceRefusalReason::DEGENERATE,
               "the trace does not constrain the " + dirs + " (conditioning " + formatNumber(fit.conditioning.ratio) +
                   ", at least " + formatNumber(o.min_conditioning) +
                   " needed): trace the buccal as well as the occlusal surfaces, on teeth spread along the arch",
               fit);
    }

    for (std::size_t k = 0; k < nl; ++k) {
        if (fit.landmark_error_mm[k] > o.max_landmark_error_mm) {
            refuse(TraceRefusalReason::LANDMARK_MISMATCH,
                   "the surface fit puts landmark " + std::to_string(k + 1) + " " +
                       formatNumber(fit.landmark_error_mm[k]) + " mm from its image point (limit max_landmark_error_mm " +
                       formatNumber(o.max_landmark_error_mm) +
                       "): the trace and the landmarks disagree; re-touch the landmarks and trace again",
                   fit);
        }
    }

    // Accepted: transform, covariance, predicted error at the targets.
    TraceResult result;
    static_cast<TraceFit&>(result) = std::move(fit);
    result.reference_to_image = trident::RigidTransform(frames::kReference, frames::kImage, t);
    result.centre_mm = l.c;
    result.lever_mm = l.lever;
    const double sigma2 = l.sum_r2 / std::max(1.0, static_cast<double>(m.size()) - 6.0);
    Mat6 inv = Mat6::Zero();
    for (int k = 0; k < 6; ++k) {
        inv += es.eigenvectors().col(k) * es.eigenvectors().col(k).transpose() / es.eigenvalues()[k];
    }
    result.covariance = sigma2 * inv;
    for (const auto& target : targets) {
        Eigen::Matrix<double, 3, 6> jt;
        const Eigen::Vector3d d = target - l.c;
        Eigen::Matrix3d cross;
        cross << 0, -d.z(), d.y(), d.z(), 0, -d.x(), -d.y(), d.x(), 0;
        jt.leftCols<3>() = -cross / l.lever;
        jt.rightCols<3>() = Eigen::Matrix3d::Identity();
        result.targets.push_back({target, std::sqrt(std::max(0.0, (jt * result.covariance * jt.transpose()).trace()))});
    }
    return result;
}

}  // namespace trident::surface_registration
