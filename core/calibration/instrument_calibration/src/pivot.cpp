#include "trident/instrument_calibration/pivot.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>

#include "trident/instrument_calibration/refusal.hpp"
#include "trident/tool_identification/rigid_fit.hpp"

namespace trident::instrument_calibration {
namespace {

std::string fmt(double v, int precision = -1) {
    std::ostringstream s;
    if (precision >= 0) {
        s.setf(std::ios::fixed);
        s.precision(precision);
    }
    s << v;
    return s.str();
}

std::string methodText(PivotMethod m) { return std::string(toString(m)); }

struct Solve {
    Eigen::Vector3d tip = Eigen::Vector3d::Zero();
    Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
    double relative_min_sv = 0.0;  // smallest / largest singular value
    double condition = std::numeric_limits<double>::infinity();
};

// [R_i | -I] [tip; pivot] = -t_i over the chosen poses, by SVD.
Solve solveAlgebraic(const std::vector<Eigen::Isometry3d>& poses, const std::vector<std::size_t>& idx) {
    const auto m = static_cast<Eigen::Index>(idx.size());
    Eigen::MatrixXd a(3 * m, 6);
    Eigen::VectorXd b(3 * m);
    for (Eigen::Index k = 0; k < m; ++k) {
        const auto& p = poses[idx[static_cast<std::size_t>(k)]];
        a.block<3, 3>(3 * k, 0) = p.linear();
        a.block<3, 3>(3 * k, 3) = -Eigen::Matrix3d::Identity();
        b.segment<3>(3 * k) = -p.translation();
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd s = svd.singularValues();
    Solve out;
    out.relative_min_sv = s(0) > 0.0 ? s(s.size() - 1) / s(0) : 0.0;
    out.condition = out.relative_min_sv > 0.0 ? 1.0 / out.relative_min_sv : std::numeric_limits<double>::infinity();
    const Eigen::VectorXd x = svd.solve(b);
    out.tip = x.head<3>();
    out.pivot = x.tail<3>();
    return out;
}

// Eqs. 10-12 on centred coordinates (the centre is unchanged by the shift).
Solve solveSphere(const std::vector<std::vector<Eigen::Vector3d>>& frames, SphereReference reference) {
    const std::size_t markers = frames.front().size();
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    std::size_t count = 0;
    for (const auto& f : frames) {
        for (const auto& p : f) c += p;
        count += f.size();
    }
    c /= static_cast<double>(count);
    const bool first = reference == SphereReference::FIRST_SAMPLE;
    const std::size_t j0 = first ? 1 : 0;
    const auto rows = static_cast<Eigen::Index>(markers * (frames.size() - j0));
    Eigen::MatrixX3d g(rows, 3);
    Eigen::VectorXd d(rows);
    Eigen::Index r = 0;
    for (std::size_t i = 0; i < markers; ++i) {
        // The reference equation subtracted: the first sample's, or the mean over the samples.
        Eigen::Vector3d ref = frames[0][i] - c;
        double ref_sq = ref.squaredNorm();
        if (!first) {
            ref.setZero();
            ref_sq = 0.0;
            for (const auto& f : frames) {
                ref += f[i] - c;
                ref_sq += (f[i] - c).squaredNorm();
            }
            ref /= static_cast<double>(frames.size());
            ref_sq /= static_cast<double>(frames.size());
        }
        for (std::size_t j = j0; j < frames.size(); ++j, ++r) {
            const Eigen::Vector3d pj = frames[j][i] - c;
            g.row(r) = 2.0 * (pj - ref).transpose();
            d(r) = pj.squaredNorm() - ref_sq;
        }
    }
    Solve out;
    const Eigen::Vector3d s = Eigen::JacobiSVD<Eigen::MatrixX3d>(g).singularValues();
    out.relative_min_sv = s(0) > 0.0 ? s(2) / s(0) : 0.0;
    out.condition = out.relative_min_sv > 0.0 ? 1.0 / out.relative_min_sv : std::numeric_limits<double>::infinity();
    out.pivot = g.colPivHouseholderQr().solve(d) + c;
    return out;
}

double orthonormalityError(const Eigen::Matrix3d& r) {
    return (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

void checkPoses(const std::vector<Eigen::Isometry3d>& poses, const PivotOptions& options) {
    for (std::size_t i = 0; i < poses.size(); ++i) {
        if (!poses[i].matrix().allFinite()) {
            throw CalibrationRefused(RefusalReason::NON_FINITE_INPUT,
                                     "pose " + std::to_string(i) + " (0-based) holds a NaN or infinite value",
                                     static_cast<double>(i));
        }
        const double err = orthonormalityError(poses[i].linear());
        if (!(err <= options.max_orthonormality_error) || poses[i].linear().determinant() < 0.0) {
            throw CalibrationRefused(RefusalReason::INVALID_INPUT,
                                     "pose " + std::to_string(i) + " (0-based) is not a rigid transform (max |R^T R - I| = " +
                                         fmt(err) + ", det R = " + fmt(poses[i].linear().determinant()) + ")",
                                     err, options.max_orthonormality_error);
        }
    }
}

std::size_t requiredSamples(const PivotOptions& options) {
    return std::max(minimumSamples(options.method), options.min_samples);
}

void checkCount(std::size_t n, const PivotOptions& options, const char* what) {
    const std::size_t need = requiredSamples(options);
    if (n < need) {
        throw CalibrationRefused(RefusalReason::TOO_FEW_SAMPLES,
                                 "pivot calibration (" + methodText(options.method) + ") needs at least " +
                                     std::to_string(need) + " " + what + ", got " + std::to_string(n),
                                 static_cast<double>(n), static_cast<double>(need));
    }
}

RotationSpread spreadOf(const std::vector<Eigen::Isometry3d>& poses, const std::vector<std::size_t>& idx) {
    std::vector<Eigen::Matrix3d> r;
    r.reserve(idx.size());
    for (auto i : idx) r.push_back(poses[i].linear());
    return measureRotationSpread(r);
}

void checkSpread(const RotationSpread& spread, const PivotOptions& options, const std::string& context) {
    if (spread.max_deg < options.min_rotation_spread_deg) {
        throw CalibrationRefused(RefusalReason::SMALL_ROTATION_SPREAD,
                                 "rotation spread " + fmt(spread.max_deg, 2) + " deg" + context +
                                     " is below the minimum " + fmt(options.min_rotation_spread_deg) +
                                     " deg (largest angle between a pose's rotation and the mean rotation): "
                                     "tilt the tool further about the pit",
                                 spread.max_deg, options.min_rotation_spread_deg);
    }
}

void checkRank(const Solve& s, const PivotOptions& options, const RotationSpread& spread, const char* system) {
    if (!(s.relative_min_sv >= options.rank_tolerance)) {
        throw CalibrationRefused(
            RefusalReason::RANK_DEFICIENT,
            std::string("pivot calibration (") + methodText(options.method) + "): the " + system +
                " is rank-deficient (smallest / largest singular value " + fmt(s.relative_min_sv) + ", tolerance " +
                fmt(options.rank_tolerance) + "); the rotations do not span two independent axes (principal spreads " +
                fmt(spread.principal_deg(0), 2) + ", " + fmt(spread.principal_deg(1), 2) + ", " +
                fmt(spread.principal_deg(2), 2) + " deg), so the tip is undetermined along the remaining axis",
            s.relative_min_sv, options.rank_tolerance);
    }
}

std::vector<std::size_t> allIndices(std::size_t n) {
    std::vector<std::size_t> idx(n);
    std::iota(idx.begin(), idx.end(), std::size_t{0});
    return idx;
}

Eigen::Vector3d residual(const Eigen::Isometry3d& pose, const Eigen::Vector3d& tip, const Eigen::Vector3d& pivot) {
    return pose.linear() * tip + pose.translation() - pivot;
}

// Fills the statistics of a solution; `used[i]` marks the samples it counts.
PivotResult finish(PivotMethod method, const std::vector<Eigen::Isometry3d>& poses, const Solve& s,
                   const std::vector<char>& used, const PivotOptions& options) {
    PivotResult r;
    r.method = method;
    r.tip_offset_mm = s.tip;
    r.pivot_point_mm = s.pivot;
    r.condition_number = s.condition;
    Eigen::Vector3d sq = Eigen::Vector3d::Zero();
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < poses.size(); ++i) {
        PivotSampleResidual e;
        e.index = i;
        e.residual_mm = residual(poses[i], s.tip, s.pivot);
        e.distance_mm = e.residual_mm.norm();
        e.used = used[i] != 0;
        if (e.used) {
            sq += e.residual_mm.cwiseAbs2();
            r.max_residual_mm = std::max(r.max_residual_mm, e.distance_mm);
            idx.push_back(i);
        } else {
            r.rejected.push_back(i);
        }
        r.residuals.push_back(e);
    }
    r.samples_used = idx.size();
    r.samples_rejected = r.rejected.size();
    const double n = static_cast<double>(std::max<std::size_t>(1, idx.size()));
    r.rms_component_mm = (sq / n).cwiseSqrt();
    r.rms_mm = std::sqrt(sq.sum() / n);
    r.rotation_spread = spreadOf(poses, idx);
    if (r.rotation_spread.principal_deg(1) < options.warn_second_axis_spread_deg) {
        r.warnings.push_back("rotation mostly about one axis (principal spreads " +
                             fmt(r.rotation_spread.principal_deg(0), 2) + ", " +
                             fmt(r.rotation_spread.principal_deg(1), 2) + ", " +
                             fmt(r.rotation_spread.principal_deg(2), 2) +
                             " deg): the tip offset along that axis is poorly determined; tilt the tool in two "
                             "directions");
    }
    if (r.samples_rejected * 5 > poses.size()) {
        r.warnings.push_back(std::to_string(r.samples_rejected) + " of " + std::to_string(poses.size()) +
                             " poses were rejected as outliers; check the recording");
    }
    return r;
}

// p_tip = mean R_i^T (P - t_i): the least-squares tip for a known pivot.
Eigen::Vector3d tipForPivot(const std::vector<Eigen::Isometry3d>& poses, const Eigen::Vector3d& pivot) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& p : poses) sum += p.linear().transpose() * (pivot - p.translation());
    return sum / static_cast<double>(poses.size());
}

PivotResult robust(const std::vector<Eigen::Isometry3d>& poses, const PivotOptions& options) {
    const std::size_t n = poses.size();
    const RobustOptions& ro = options.robust;
    const double k = ro.rejection_sigma;
    const double floor_mm = ro.min_threshold_mm;
    if (!(k > 0.0) || !std::isfinite(k) || !(floor_mm >= 0.0) || ro.hypotheses < 0) {
        throw CalibrationRefused(RefusalReason::INVALID_INPUT,
                                 "pivot calibration (robust): expected rejection_sigma > 0, min_threshold_mm >= 0 and "
                                 "hypotheses >= 0, got " + fmt(k) + ", " + fmt(floor_mm) + ", " +
                                     std::to_string(ro.hypotheses));
    }
    std::vector<char> inlier(n, 1);
    std::vector<double> d2(n);

    auto distances = [&](const Solve& s) {
        for (std::size_t i = 0; i < n; ++i) d2[i] = residual(poses[i], s.tip, s.pivot).squaredNorm();
    };

    // Least-median-of-squares start.
    if (ro.hypotheses > 0) {
        std::mt19937_64 rng(ro.seed);
        std::uniform_int_distribution<std::size_t> pick(0, n - 1);
        double best = std::numeric_limits<double>::infinity();
        std::vector<double> scratch(n);
        constexpr std::size_t kSubset = 4;
        for (int h = 0; h < ro.hypotheses; ++h) {
            std::vector<std::size_t> subset;
            while (subset.size() < kSubset) {
                const std::size_t i = pick(rng);
                if (std::find(subset.begin(), subset.end(), i) == subset.end()) subset.push_back(i);
            }
            const Solve s = solveAlgebraic(poses, subset);
            if (!(s.relative_min_sv >= std::max(options.rank_tolerance, 1e-4))) continue;  // degenerate subset
            distances(s);
            scratch = d2;
            auto mid = scratch.begin() + static_cast<std::ptrdiff_t>(n / 2);
            std::nth_element(scratch.begin(), mid, scratch.end());
            if (*mid < best) {
                best = *mid;
                // Inliers of the best hypothesis: d <= k * robust RMS. For isotropic Gaussian
                // residuals d^2 / sigma_axis^2 is chi-square(3), median 2.366, RMS(d) = sqrt(3) sigma_axis;
                // (1 + 5 / (n - 6)) is Rousseeuw's small-sample correction.
                const double rms = std::sqrt(3.0 * best / 2.366) * (1.0 + 5.0 / (static_cast<double>(n) - 6.0));
                const double thr = std::max(k * rms, floor_mm);
                for (std::size_t i = 0; i < n; ++i) inlier[i] = std::sqrt(d2[i]) <= thr ? 1 : 0;
            }
        }
    }

    PivotResult result;
    Solve s;
    int it = 0;
    double threshold = 0.0;
    for (it = 1; it <= std::max(1, ro.max_iterations); ++it) {
        std::vector<std::size_t> idx;
        for (std::size_t i = 0; i < n; ++i)
            if (inlier[i]) idx.push_back(i);
        if (idx.size() < requiredSamples(options)) {
            throw CalibrationRefused(RefusalReason::TOO_FEW_SAMPLES,
                                     "pivot calibration (robust): only " + std::to_string(idx.size()) + " of " +
                                         std::to_string(n) + " poses are left after rejecting outliers, at least " +
                                         std::to_string(requiredSamples(options)) + " are needed",
                                     static_cast<double>(idx.size()), static_cast<double>(requiredSamples(options)));
        }
        s = solveAlgebraic(poses, idx);
        checkRank(s, options, spreadOf(poses, idx), "system [R_i | -I] of the inliers");
        distances(s);
        double sum = 0.0;
        for (auto i : idx) sum += d2[i];
        const double sigma = std::sqrt(sum / static_cast<double>(idx.size()));
        threshold = std::max(k * sigma, floor_mm);
        std::vector<char> next(n);
        for (std::size_t i = 0; i < n; ++i) next[i] = std::sqrt(d2[i]) <= threshold ? 1 : 0;
        if (next == inlier) break;
        if (it == std::max(1, ro.max_iterations)) break;  // keep the set the last fit used
        inlier = std::move(next);
    }
    result = finish(PivotMethod::ROBUST, poses, s, inlier, options);
    result.iterations = std::min(it, std::max(1, ro.max_iterations));
    result.rejection_threshold_mm = threshold;
    if (result.samples_rejected > 0) {
        checkSpread(result.rotation_spread, options, " of the poses left after rejecting outliers");
    }
    return result;
}

}  // namespace

std::string_view toString(PivotMethod method) {
    switch (method) {
        case PivotMethod::SPHERE: return "sphere";
        case PivotMethod::ALGEBRAIC: return "algebraic";
        case PivotMethod::ROBUST: return "robust";
    }
    return "unknown";
}

std::optional<PivotMethod> parsePivotMethod(std::string_view name) {
    if (name == "sphere") return PivotMethod::SPHERE;
    if (name == "algebraic") return PivotMethod::ALGEBRAIC;
    if (name == "robust") return PivotMethod::ROBUST;
    return std::nullopt;
}

std::size_t minimumSamples(PivotMethod method) {
    switch (method) {
        case PivotMethod::SPHERE: return 4;
        case PivotMethod::ALGEBRAIC: return 3;
        case PivotMethod::ROBUST: return 8;
    }
    return 3;
}

PivotResult calibratePivot(const std::vector<Eigen::Isometry3d>& poses, const PivotOptions& options) {
    checkPoses(poses, options);
    checkCount(poses.size(), options, "poses");
    const auto idx = allIndices(poses.size());
    const RotationSpread spread = spreadOf(poses, idx);
    checkSpread(spread, options, "");
    const std::vector<char> all(poses.size(), 1);
    switch (options.method) {
        case PivotMethod::ALGEBRAIC: {
            const Solve s = solveAlgebraic(poses, idx);
            checkRank(s, options, spread, "system [R_i | -I]");
            return finish(PivotMethod::ALGEBRAIC, poses, s, all, options);
        }
        case PivotMethod::SPHERE: {
            if (options.sphere_points.empty()) {
                throw CalibrationRefused(RefusalReason::INVALID_INPUT,
                                         "pivot calibration (sphere) from poses needs at least one tool-frame point");
            }
            for (const auto& p : options.sphere_points) {
                if (!p.allFinite()) {
                    throw CalibrationRefused(RefusalReason::NON_FINITE_INPUT,
                                             "pivot calibration (sphere): a sphere point is not finite");
                }
            }
            std::vector<std::vector<Eigen::Vector3d>> frames;
            frames.reserve(poses.size());
            for (const auto& p : poses) {
                std::vector<Eigen::Vector3d> f;
                for (const auto& q : options.sphere_points) f.push_back(p * q);
                frames.push_back(std::move(f));
            }
            Solve s = solveSphere(frames, options.sphere_reference);
            checkRank(s, options, spread, "sphere system G (eq. 11)");
            s.tip = tipForPivot(poses, s.pivot);
            return finish(PivotMethod::SPHERE, poses, s, all, options);
        }
        case PivotMethod::ROBUST: return robust(poses, options);
    }
    throw CalibrationRefused(RefusalReason::INVALID_INPUT, "unknown pivot calibration method");
}

namespace {

// Every marker frame holds the same number of finite markers; returns that number.
std::size_t checkMarkerFrames(const std::vector<std::vector<Eigen::Vector3d>>& frames) {
    const std::size_t m = frames.empty() ? 0 : frames.front().size();
    for (std::size_t j = 0; j < frames.size(); ++j) {
        if (frames[j].size() != m) {
            throw CalibrationRefused(RefusalReason::INVALID_INPUT, "marker frame " + std::to_string(j) + " has " +
                                                                       std::to_string(frames[j].size()) +
                                                                       " markers, frame 0 has " + std::to_string(m));
        }
        for (std::size_t i = 0; i < m; ++i) {
            if (!frames[j][i].allFinite()) {
                throw CalibrationRefused(RefusalReason::NON_FINITE_INPUT,
                                         "marker " + std::to_string(i) + " of frame " + std::to_string(j) +
                                             " (0-based) holds a NaN or infinite value",
                                         static_cast<double>(j));
            }
        }
    }
    return m;
}

}  // namespace

Eigen::Vector3d sphereCentre(const std::vector<std::vector<Eigen::Vector3d>>& frames, double rank_tolerance,
                             SphereReference reference) {
    if (frames.size() < 2) {
        throw CalibrationRefused(RefusalReason::TOO_FEW_SAMPLES,
                                 "the sphere fit (eqs. 10-12) needs at least 2 marker frames, got " +
                                     std::to_string(frames.size()),
                                 static_cast<double>(frames.size()), 2.0);
    }
    const std::size_t m = checkMarkerFrames(frames);
    if (m == 0) throw CalibrationRefused(RefusalReason::INVALID_INPUT, "the sphere fit needs at least one marker");
    const Solve s = solveSphere(frames, reference);
    if (!(s.relative_min_sv >= rank_tolerance)) {
        throw CalibrationRefused(RefusalReason::RANK_DEFICIENT,
                                 "the sphere system G (eq. 11) is rank-deficient (smallest / largest singular value " +
                                     fmt(s.relative_min_sv) + ", tolerance " + fmt(rank_tolerance) +
                                     "): the markers do not move over a sphere",
                                 s.relative_min_sv, rank_tolerance);
    }
    return s.pivot;
}

PivotResult calibratePivotFromMarkers(const std::vector<std::vector<Eigen::Vector3d>>& frames,
                                      const PivotOptions& options, const std::vector<Eigen::Vector3d>& model) {
    const std::size_t m = checkMarkerFrames(frames);
    checkCount(frames.size(), options, "marker frames");
    if (m < 3) {
        throw CalibrationRefused(RefusalReason::INVALID_INPUT,
                                 "pivot calibration from markers needs at least 3 markers a frame (for the tool "
                                 "pose), got " + std::to_string(m));
    }
    const std::vector<Eigen::Vector3d>& ref = model.empty() ? frames.front() : model;
    if (ref.size() != m) {
        throw CalibrationRefused(RefusalReason::INVALID_INPUT, "the tool model has " + std::to_string(ref.size()) +
                                                                   " markers, the frames have " + std::to_string(m));
    }
    std::vector<Eigen::Isometry3d> poses;
    poses.reserve(frames.size());
    for (std::size_t j = 0; j < frames.size(); ++j) {
        const auto fit = tool_identification::fitRigid(ref, frames[j], {}, tool_identification::Weighting::UNIT);
        if (!fit.valid) {
            throw CalibrationRefused(RefusalReason::INVALID_INPUT,
                                     "marker frame " + std::to_string(j) + ": the rigid fit failed (" + fit.message + ")");
        }
        poses.push_back(fit.transform);
    }
    if (options.method != PivotMethod::SPHERE) return calibratePivot(poses, options);

    const auto idx = allIndices(poses.size());
    const RotationSpread spread = spreadOf(poses, idx);
    checkSpread(spread, options, "");
    const Solve sphere = solveSphere(frames, options.sphere_reference);
    checkRank(sphere, options, spread, "sphere system G (eq. 11)");
    Solve s = sphere;
    s.tip = tipForPivot(poses, s.pivot);
    return finish(PivotMethod::SPHERE, poses, s, std::vector<char>(poses.size(), 1), options);
}

}  // namespace trident::instrument_calibration
