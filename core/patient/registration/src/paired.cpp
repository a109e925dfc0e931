#include "trident/registration/paired.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <algorithm>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <tuple>
#include <sstream>

#include "trident/registration/refusal.hpp"

namespace trident::registration {
namespace {

Eigen::Matrix3Xd toMatrix(const std::vector<Eigen::Vector3d>& points) {
    Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(points.size()));
    for (std::size_t i = 0; i < points.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = points[i];
    return m;
}

void checkFinite(const std::vector<Eigen::Vector3d>& points, const std::string& what) {
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (!points[i].allFinite()) {
            throw RegistrationRefused(RefusalReason::NON_FINITE_INPUT,
                                      what + " " + std::to_string(i + 1) + " has a NaN or infinite coordinate");
        }
    }
}

// RMS spread of the points along their principal axes (descending), mm.
Eigen::Vector3d principalSpread(const std::vector<Eigen::Vector3d>& points) {
    const Eigen::Matrix3Xd m = toMatrix(points);
    const Eigen::Matrix3Xd c = m.colwise() - m.rowwise().mean();
    const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(c);
    return svd.singularValues() / std::sqrt(static_cast<double>(points.size()));
}

void checkGeometry(const std::vector<Eigen::Vector3d>& points, const std::string& what, double min_spread) {
    if (points.size() < 3) {
        throw RegistrationRefused(RefusalReason::TOO_FEW_POINTS,
                                  "need at least 3 fiducials, got " + std::to_string(points.size()) +
                                      (what.empty() ? "" : " (" + what + ")"));
    }
    const double s = principalSpread(points)(1);
    if (!(s >= min_spread)) {
        throw RegistrationRefused(RefusalReason::COLLINEAR,
                                  std::to_string(points.size()) + " fiducials" + (what.empty() ? "" : " (" + what + ")") +
                                      " are collinear (RMS distance from their common line " + formatNumber(s) +
                                      " mm, at least " + formatNumber(min_spread) + " mm needed)");
    }
}

Eigen::Isometry3d fit(const std::vector<Eigen::Vector3d>& fixed, const std::vector<Eigen::Vector3d>& moving) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.matrix() = Eigen::umeyama(toMatrix(moving), toMatrix(fixed), false);
    return t;
}

// Fitzpatrick's formula without the checks (the fiducials are known to be well spread).
double tre(const std::vector<Eigen::Vector3d>& fiducials, const Eigen::Vector3d& target, double fle) {
    const Eigen::Matrix3Xd m = toMatrix(fiducials);
    const Eigen::Vector3d centroid = m.rowwise().mean();
    const Eigen::Matrix3Xd c = m.colwise() - centroid;
    const double n = static_cast<double>(fiducials.size());
    const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(c, Eigen::ComputeFullU);
    const Eigen::Vector3d var = svd.singularValues().cwiseAbs2() / n;  // variance along each axis
    const Eigen::Vector3d r = svd.matrixU().transpose() * (target - centroid);
    double sum = 0.0;
    for (int k = 0; k < 3; ++k) {
        const double f2 = var.sum() - var(k);        // mean squared distance from axis k
        const double d2 = r.squaredNorm() - r(k) * r(k);  // squared distance of the target from axis k
        sum += d2 / f2;
    }
    return std::sqrt(fle * fle / n * (1.0 + sum / 3.0));
}

}  // namespace

double predictTre(const std::vector<Eigen::Vector3d>& fiducials, const Eigen::Vector3d& target, double fle_mm) {
    checkFinite(fiducials, "fiducial");
    if (!target.allFinite()) throw RegistrationRefused(RefusalReason::NON_FINITE_INPUT, "the target is not finite");
    if (!(fle_mm >= 0.0) || !std::isfinite(fle_mm)) {
        throw RegistrationRefused(RefusalReason::INVALID_INPUT, "FLE must be a finite number >= 0, got " + formatNumber(fle_mm));
    }
    checkGeometry(fiducials, "", fiducials.size() < 3 ? 0.0 : std::max(1e-6, 1e-3 * principalSpread(fiducials)(0)));
    return tre(fiducials, target, fle_mm);
}

Eigen::Vector3d toReference(const trident::RigidTransform& reference_to_world, const Eigen::Vector3d& tip_world) {
    return reference_to_world.inverse().applyToPoint(tip_world);
}

namespace {

// Pairs farther apart than this (under the fit) are not the same fiducial.
double pairingGate(const PairedOptions& options) { return std::max(1.0, 6.0 * options.fle_mm); }

// One fiducial pair: fixed index, moving index.
struct Pair {
    int f = -1;
    int m = -1;
};

std::vector<Eigen::Vector3d> fixedOf(const std::vector<Pair>& pairs, const std::vector<Eigen::Vector3d>& fixed) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& p : pairs) out.push_back(fixed[static_cast<std::size_t>(p.f)]);
    return out;
}

std::vector<Eigen::Vector3d> movingOf(const std::vector<Pair>& pairs, const std::vector<Eigen::Vector3d>& moving) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& p : pairs) out.push_back(moving[static_cast<std::size_t>(p.m)]);
    return out;
}

bool wellSpread(const std::vector<Eigen::Vector3d>& f, const std::vector<Eigen::Vector3d>& m, double min_spread) {
    return f.size() >= 3 && principalSpread(f)(1) >= min_spread && principalSpread(m)(1) >= min_spread;
}

std::string fiducialList(const std::vector<int>& fixed_indices) {
    std::string s;
    for (std::size_t i = 0; i < fixed_indices.size(); ++i) {
        s += (i == 0 ? "" : i + 1 == fixed_indices.size() ? " and " : ", ") + std::to_string(fixed_indices[i] + 1);
    }
    return s;
}

double rotationAngleDeg(const Eigen::Matrix3d& r) {
    return Eigen::AngleAxisd(r).angle() * 180.0 / std::numbers::pi;
}

// The fiducial to exclude next (step 3 of the header): among the pairs whose leave-one-out ratio
// e_i / s_i exceeds the limit, the one whose removal leaves the most consistent fit (lowest RMS FRE of
// the others). A high-leverage fiducial that an outlier pulls away has a large ratio too, but removing
// it leaves the outlier in; the outlier's removal is what makes the others agree. nullopt: nothing to
// exclude (no ratio above the limit, fewer than 4 pairs, or the others alone are collinear).
struct LeaveOneOut {
    std::size_t pair = 0;
    double error_mm = 0.0, expected_mm = 0.0, ratio = 0.0;
    double rest_rms_mm = 0.0;
};
std::optional<LeaveOneOut> outlierToExclude(const std::vector<Pair>& pairs, const std::vector<Eigen::Vector3d>& fixed,
                                            const std::vector<Eigen::Vector3d>& moving, const PairedOptions& options) {
    if (pairs.size() < 4) return std::nullopt;
    std::optional<LeaveOneOut> best;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
        std::vector<Pair> others = pairs;
        others.erase(others.begin() + static_cast<std::ptrdiff_t>(i));
        const auto f = fixedOf(others, fixed), m = movingOf(others, moving);
        if (!wellSpread(f, m, options.min_line_spread_mm)) continue;  // fiducial i cannot be checked
        const Eigen::Isometry3d t = fit(f, m);
        const Eigen::Vector3d fi = fixed[static_cast<std::size_t>(pairs[i].f)];
        const double e = (t * moving[static_cast<std::size_t>(pairs[i].m)] - fi).norm();
        const double s = std::hypot(options.fle_mm, tre(f, fi, options.fle_mm));
        if (e / s <= options.outlier_factor) continue;
        double s2 = 0.0;
        for (std::size_t k = 0; k < f.size(); ++k) s2 += (t * m[k] - f[k]).squaredNorm();
        const double rest = std::sqrt(s2 / static_cast<double>(f.size()));
        if (!best || rest < best->rest_rms_mm) best = LeaveOneOut{i, e, s, e / s, rest};
    }
    return best;
}

void validateOptions(const PairedOptions& o) {
    const auto positive = [](double v, const std::string& what) {
        if (!(v > 0.0) || !std::isfinite(v)) {
            throw RegistrationRefused(RefusalReason::INVALID_INPUT, what + " must be a positive number, got " + formatNumber(v));
        }
    };
    positive(o.fle_mm, "FLE (mm)");
    positive(o.outlier_factor, "the outlier factor");
    positive(o.max_fre_mm, "registration.max_fre_mm");
    positive(o.max_fiducial_error_mm, "registration.max_fiducial_error_mm");
    if (!(o.min_line_spread_mm >= 0.0)) {
        throw RegistrationRefused(RefusalReason::INVALID_INPUT,
                                  "the collinearity limit must be >= 0 mm, got " + formatNumber(o.min_line_spread_mm));
    }
    if (o.min_fiducials < 3) {
        throw RegistrationRefused(RefusalReason::INVALID_INPUT,
                                  "registration.min_fiducials must be at least 3, got " + std::to_string(o.min_fiducials));
    }
}

// Order-free pairing (step 2 of the header): the pairs, and the fiducials left without a partner.
std::vector<Pair> pairByDistances(const std::vector<Eigen::Vector3d>& fixed, const std::vector<Eigen::Vector3d>& moving,
                                  const PairedOptions& options) {
    const double gate = pairingGate(options);
    const auto c = findCorrespondence(fixed, moving, gate, 2.0 * options.fle_mm);
    if (c.matched < 3) {
        throw RegistrationRefused(RefusalReason::NO_CORRESPONDENCE,
                                  "no consistent correspondence: at most " + std::to_string(c.matched) + " of the " +
                                      std::to_string(fixed.size()) + " image fiducials and " +
                                      std::to_string(moving.size()) + " tracker points agree in their mutual distances within " +
                                      formatNumber(gate) + " mm");
    }
    if (c.ambiguous) {
        throw RegistrationRefused(RefusalReason::AMBIGUOUS,
                                  "the correspondence is ambiguous: two different pairings fit with RMS " +
                                      formatNumber(c.rms_mm) + " and " + formatNumber(c.second_rms_mm) +
                                      " mm (the layout is nearly symmetric); give the points in the image's order with --ordered");
    }
    std::vector<Pair> pairs;
    for (std::size_t i = 0; i < fixed.size(); ++i) {
        if (c.moving_index[i] >= 0) pairs.push_back({static_cast<int>(i), c.moving_index[i]});
    }
    return pairs;
}

// Fiducials without a partner: an outlier when an unpaired tracker point lies near where the pairs
// place it, else missing. Unpaired tracker points left over are extras.
void classifyUnpaired(const std::vector<Eigen::Vector3d>& fixed, const std::vector<Eigen::Vector3d>& moving,
                      const std::vector<Pair>& pairs, PairedResult& result) {
    const Eigen::Isometry3d t = fit(fixedOf(pairs, fixed), movingOf(pairs, moving));
    std::vector<bool> fixed_paired(fixed.size(), false), moving_paired(moving.size(), false);
    for (const auto& p : pairs) {
        fixed_paired[static_cast<std::size_t>(p.f)] = true;
        moving_paired[static_cast<std::size_t>(p.m)] = true;
    }
    // Nearest (fiducial, unpaired tracker point) pairs first.
    std::vector<std::tuple<double, int, int>> near;
    for (std::size_t i = 0; i < fixed.size(); ++i) {
        if (fixed_paired[i]) continue;
        for (std::size_t j = 0; j < moving.size(); ++j) {
            if (moving_paired[j]) continue;
            const double d = (t * moving[j] - fixed[i]).norm();
            if (d <= kOutlierSearchMm) near.emplace_back(d, static_cast<int>(i), static_cast<int>(j));
        }
    }
    std::sort(near.begin(), near.end());
    for (const auto& [d, i, j] : near) {
        if (fixed_paired[static_cast<std::size_t>(i)] || moving_paired[static_cast<std::size_t>(j)]) continue;
        fixed_paired[static_cast<std::size_t>(i)] = moving_paired[static_cast<std::size_t>(j)] = true;
        ExcludedFiducial x;
        x.fixed_index = i;
        x.moving_index = j;
        x.error_mm = d;
        x.reason = "fiducial " + std::to_string(i + 1) + " is an outlier: tracker point " + std::to_string(j + 1) +
                   ", the nearest one left, lies " + formatNumber(d) + " mm from where the other fiducials place it";
        result.outliers.push_back(x);
    }
    for (std::size_t i = 0; i < fixed.size(); ++i) {
        if (!fixed_paired[i]) result.missing.push_back(static_cast<int>(i));
    }
    for (std::size_t j = 0; j < moving.size(); ++j) {
        if (!moving_paired[j]) result.extra_moving.push_back(static_cast<int>(j));
    }
}

// In ordered mode: when the points fit in another order than the given one, refuse WRONG_ORDER.
void refuseAnOrderThatDoesNotFit(const std::vector<Eigen::Vector3d>& fixed, const std::vector<Eigen::Vector3d>& moving,
                                 const std::vector<Pair>& pairs, std::size_t given, const PairedResult& result,
                                 const PairedOptions& options, const std::string& fixed_frame, const std::string& moving_frame) {
    std::optional<PairedResult> probe;
    try {
        PairedOptions free = options;
        free.ordered = false;
        probe = registerPoints(fixed, moving, {}, free, fixed_frame, moving_frame);
    } catch (const RegistrationRefused&) {
        return;  // no order fits within the policy
    }
    bool same = true;
    for (const auto& p : pairs) same = same && probe->correspondence[static_cast<std::size_t>(p.f)] == p.m;
    if (same && probe->used.size() <= pairs.size()) return;
    double given_rms = 0.0;
    {
        std::vector<Eigen::Vector3d> f(fixed.begin(), fixed.begin() + static_cast<std::ptrdiff_t>(given)),
            m(moving.begin(), moving.begin() + static_cast<std::ptrdiff_t>(given));
        const Eigen::Isometry3d t = fit(f, m);
        for (std::size_t i = 0; i < given; ++i) given_rms += (t * m[i] - f[i]).squaredNorm();
        given_rms = std::sqrt(given_rms / static_cast<double>(given));
    }
    std::vector<int> everyone(fixed.size());
    std::iota(everyone.begin(), everyone.end(), 0);
    throw FitRefused(RefusalReason::WRONG_ORDER,
                     "the tracker points do not fit in the given order (FRE RMS " + formatNumber(given_rms) + " mm over " +
                         std::to_string(given) + " fiducials); paired by their mutual distances they fit with FRE RMS " +
                         formatNumber(probe->fre_rms_mm) + " mm: drop --ordered, or give the points in the image's order",
                     result, everyone);
}

// Step 1 of the header: everything checked before any pairing.
void checkInput(const std::vector<Eigen::Vector3d>& fixed, const std::vector<Eigen::Vector3d>& moving,
                const std::vector<Eigen::Vector3d>& targets, const PairedOptions& options, const std::string& fixed_frame,
                const std::string& moving_frame) {
    validateOptions(options);
    checkFinite(fixed, "image fiducial");
    checkFinite(moving, "tracker point");
    checkFinite(targets, "target");
    const std::size_t min_used = static_cast<std::size_t>(options.min_fiducials);
    if (fixed.size() < min_used || moving.size() < min_used) {
        throw RegistrationRefused(RefusalReason::TOO_FEW_POINTS,
                                  "need at least " + std::to_string(min_used) + " fiducials, got " +
                                      std::to_string(fixed.size()) + " in the image (" + fixed_frame + ") and " +
                                      std::to_string(moving.size()) + " tracker points (" + moving_frame + ")");
    }
    if (options.ordered && fixed.size() != moving.size()) {
        throw RegistrationRefused(RefusalReason::COUNT_MISMATCH,
                                  "in the given order (--ordered) every image fiducial needs its tracker point: " +
                                      std::to_string(fixed.size()) + " fiducials (" + fixed_frame + ") and " +
                                      std::to_string(moving.size()) + " tracker points (" + moving_frame +
                                      "); without --ordered the matching subset is found");
    }
    checkGeometry(fixed, fixed_frame, options.min_line_spread_mm);
    checkGeometry(moving, moving_frame, options.min_line_spread_mm);
    const double gate = pairingGate(options);
    for (std::size_t i = 0; i < fixed.size(); ++i) {
        for (std::size_t j = i + 1; j < fixed.size(); ++j) {
            const double d = (fixed[i] - fixed[j]).norm();
            if (d < gate) {
                throw RegistrationRefused(RefusalReason::INVALID_INPUT,
                                          "image fiducials " + std::to_string(i + 1) + " and " + std::to_string(j + 1) +
                                              " are " + formatNumber(d) + " mm apart, closer than the pairing gate of " +
                                              formatNumber(gate) + " mm: remove the duplicate");
            }
        }
    }
}

// Step 2: the pairs, as given or found from the distances (then the unpaired are classified in `result`).
std::vector<Pair> pairUp(const std::vector<Eigen::Vector3d>& fixed, const std::vector<Eigen::Vector3d>& moving,
                         const PairedOptions& options, PairedResult& result) {
    std::vector<Pair> pairs;
    if (options.ordered) {
        for (std::size_t i = 0; i < fixed.size(); ++i) pairs.push_back({static_cast<int>(i), static_cast<int>(i)});
        return pairs;
    }
    pairs = pairByDistances(fixed, moving, options);
    if (pairs.size() < 4) {
        throw RegistrationRefused(RefusalReason::NO_CORRESPONDENCE,
                                  "only 3 of the " + std::to_string(fixed.size()) + " image fiducials and " +
                                      std::to_string(moving.size()) +
                                      " tracker points agree in their mutual distances: a pairing found from the "
                                      "distances needs a fourth fiducial to confirm it; touch more fiducials, or give "
                                      "the points in the image's order with --ordered");
    }
    classifyUnpaired(fixed, moving, pairs, result);
    return pairs;
}

// Step 3: leave-one-out outliers excluded one at a time (into result.outliers); returns the pairs kept.
// `paired` is every pair before exclusion (for the wrong-order check).
std::vector<Pair> excludeOutliers(std::vector<Pair> pairs, std::size_t paired, const std::vector<Eigen::Vector3d>& fixed,
                                  const std::vector<Eigen::Vector3d>& moving, const PairedOptions& options,
                                  PairedResult& result, const std::string& fixed_frame, const std::string& moving_frame) {
    const std::size_t min_used = static_cast<std::size_t>(options.min_fiducials);
    while (const auto worst = outlierToExclude(pairs, fixed, moving, options)) {
        const Pair bad = pairs[worst->pair];
        std::vector<Pair> rest = pairs;
        rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(worst->pair));
        const std::string what = "fiducial " + std::to_string(bad.f + 1) + " (tracker point " + std::to_string(bad.m + 1) +
                                 ") lies " + formatNumber(worst->error_mm) + " mm from where the other " +
                                 std::to_string(rest.size()) + " fiducials place it, " + formatNumber(worst->ratio) +
                                 " times the " + formatNumber(worst->expected_mm) + " mm that an FLE of " +
                                 formatNumber(options.fle_mm) + " mm explains (limit " +
                                 formatNumber(options.outlier_factor) + ")";
        if (rest.size() < min_used || !wellSpread(fixedOf(rest, fixed), movingOf(rest, moving), options.min_line_spread_mm)) {
            if (options.ordered) refuseAnOrderThatDoesNotFit(fixed, moving, pairs, paired, result, options, fixed_frame, moving_frame);
            throw FitRefused(RefusalReason::OUTLIER,
                             what + "; without it " + std::to_string(rest.size()) +
                                 " fiducials remain, too few for a well-conditioned fit (at least " + std::to_string(min_used) +
                                 ", not collinear): re-touch fiducial " + std::to_string(bad.f + 1),
                             result, {bad.f});
        }
        ExcludedFiducial x;
        x.fixed_index = bad.f;
        x.moving_index = bad.m;
        x.error_mm = worst->error_mm;
        x.ratio = worst->ratio;
        x.reason = what + ": excluded";
        result.outliers.push_back(x);
        pairs = std::move(rest);
    }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.f < b.f; });
    return pairs;
}

// Step 4: the fit over the used pairs into `result` (FRE, correspondence, the outliers' distances under
// it, the fit before exclusion over `all_pairs`, the warnings).
void fitUsed(const std::vector<Pair>& pairs, const std::vector<Pair>& all_pairs, const std::vector<Eigen::Vector3d>& fixed,
             const std::vector<Eigen::Vector3d>& moving, PairedResult& result, const std::string& fixed_frame,
             const std::string& moving_frame) {
    const auto used_fixed = fixedOf(pairs, fixed), used_moving = movingOf(pairs, moving);
    const Eigen::Isometry3d t = fit(used_fixed, used_moving);
    result.moving_to_fixed = RigidTransform(moving_frame, fixed_frame, t);
    result.fre_mm.assign(fixed.size(), std::numeric_limits<double>::quiet_NaN());
    result.correspondence.assign(fixed.size(), -1);
    double sum2 = 0.0;
    for (const auto& p : pairs) {
        const double e = (t * moving[static_cast<std::size_t>(p.m)] - fixed[static_cast<std::size_t>(p.f)]).norm();
        result.used.push_back(p.f);
        result.fre_mm[static_cast<std::size_t>(p.f)] = e;
        result.correspondence[static_cast<std::size_t>(p.f)] = p.m;
        result.max_fre_mm = std::max(result.max_fre_mm, e);
        sum2 += e * e;
    }
    result.fre_rms_mm = std::sqrt(sum2 / static_cast<double>(pairs.size()));
    for (auto& x : result.outliers) {
        x.error_mm = (t * moving[static_cast<std::size_t>(x.moving_index)] - fixed[static_cast<std::size_t>(x.fixed_index)]).norm();
    }
    if (!result.outliers.empty()) {
        const auto f = fixedOf(all_pairs, fixed), m = movingOf(all_pairs, moving);
        const Eigen::Isometry3d b = fit(f, m);
        FitBeforeExclusion before;
        before.moving_to_fixed = RigidTransform(moving_frame, fixed_frame, b);
        before.fiducials = static_cast<int>(all_pairs.size());
        double s2 = 0.0;
        for (std::size_t i = 0; i < f.size(); ++i) s2 += (b * m[i] - f[i]).squaredNorm();
        before.fre_rms_mm = std::sqrt(s2 / static_cast<double>(f.size()));
        const Eigen::Vector3d centroid = toMatrix(used_fixed).rowwise().mean();
        before.translation_change_mm = ((b * t.inverse()) * centroid - centroid).norm();
        before.rotation_change_deg = rotationAngleDeg(b.linear() * t.linear().transpose());
        result.before_exclusion = before;
    }
    for (const auto& x : result.outliers) result.warnings.push_back(x.reason);
    if (!result.missing.empty()) {
        result.warnings.push_back("fiducial" + std::string(result.missing.size() > 1 ? "s " : " ") +
                                  fiducialList(result.missing) + " matched no tracker point (not touched?)");
    }
    if (!result.extra_moving.empty()) {
        result.warnings.push_back("tracker point" + std::string(result.extra_moving.size() > 1 ? "s " : " ") +
                                  fiducialList(result.extra_moving) + " matched no image fiducial and " +
                                  (result.extra_moving.size() > 1 ? "were" : "was") + " left out");
    }
    if (pairs.size() < 4) result.warnings.push_back("with 3 fiducials an outlier cannot be detected; use at least 4");
}

// Step 6: a fit beyond the site's limits is refused, naming the fiducials to re-touch.
void refuseBeyondLimits(const std::vector<Pair>& pairs, const PairedResult& result, const PairedOptions& options) {
    std::vector<int> over;
    for (const auto& p : pairs) {
        if (result.fre_mm[static_cast<std::size_t>(p.f)] > options.max_fiducial_error_mm) over.push_back(p.f);
    }
    if (result.fre_rms_mm <= options.max_fre_mm && over.empty()) return;
    std::ostringstream msg;
    msg << "the fit is beyond the site's limits: FRE RMS " << formatNumber(result.fre_rms_mm) << " mm over " << pairs.size()
        << " fiducials (limit registration.max_fre_mm " << formatNumber(options.max_fre_mm) << ")";
    if (!over.empty()) {
        msg << "; fiducial" << (over.size() > 1 ? "s " : " ") << fiducialList(over) << " with FRE";
        for (std::size_t i = 0; i < over.size(); ++i) {
            msg << (i ? ", " : " ") << formatNumber(result.fre_mm[static_cast<std::size_t>(over[i])]);
        }
        msg << " mm (limit registration.max_fiducial_error_mm " << formatNumber(options.max_fiducial_error_mm) << ")";
    }
    // Re-touch the fiducials over the limit, or the worst when only the RMS is over.
    std::vector<int> retouch = over;
    if (retouch.empty()) {
        retouch.push_back(std::max_element(pairs.begin(), pairs.end(), [&](const Pair& a, const Pair& b) {
                              return result.fre_mm[static_cast<std::size_t>(a.f)] < result.fre_mm[static_cast<std::size_t>(b.f)];
                          })->f);
    }
    msg << ": re-touch fiducial" << (retouch.size() > 1 ? "s " : " ") << fiducialList(retouch);
    throw FitRefused(RefusalReason::POOR_FIT, msg.str(), result, retouch);
}

}  // namespace

PairedResult registerPoints(const std::vector<Eigen::Vector3d>& fixed, const std::vector<Eigen::Vector3d>& moving,
                            const std::vector<Eigen::Vector3d>& targets, const PairedOptions& options,
                            const std::string& fixed_frame, const std::string& moving_frame) {
    checkInput(fixed, moving, targets, options, fixed_frame, moving_frame);
    PairedResult result;
    const std::vector<Pair> paired = pairUp(fixed, moving, options, result);
    std::vector<Pair> all_pairs = paired;  // with the outliers beyond the gate: the fit before exclusion
    for (const auto& x : result.outliers) all_pairs.push_back({x.fixed_index, x.moving_index});
    const std::vector<Pair> used =
        excludeOutliers(paired, all_pairs.size(), fixed, moving, options, result, fixed_frame, moving_frame);
    // Step 5: conditioning of what is left.
    if (used.size() < static_cast<std::size_t>(options.min_fiducials)) {
        throw RegistrationRefused(RefusalReason::TOO_FEW_POINTS, "only " + std::to_string(used.size()) +
                                                                     " fiducials could be paired, at least " +
                                                                     std::to_string(options.min_fiducials) + " needed");
    }
    checkGeometry(fixedOf(used, fixed), "the fiducials used, " + fixed_frame, options.min_line_spread_mm);
    checkGeometry(movingOf(used, moving), "the fiducials used, " + moving_frame, options.min_line_spread_mm);
    fitUsed(used, all_pairs, fixed, moving, result, fixed_frame, moving_frame);
    const bool beyond = result.fre_rms_mm > options.max_fre_mm || result.max_fre_mm > options.max_fiducial_error_mm;
    if (options.ordered && (!result.outliers.empty() || beyond)) {  // a wrong order says so, before the limits
        refuseAnOrderThatDoesNotFit(fixed, moving, used, all_pairs.size(), result, options, fixed_frame, moving_frame);
    }
    refuseBeyondLimits(used, result, options);
    // Step 7: TRE from the fiducials used.
    const auto used_fixed = fixedOf(used, fixed);
    for (const auto& r : targets) result.predicted_tre_mm.push_back(tre(used_fixed, r, options.fle_mm));
    return result;
}

LandmarkCheck checkLandmark(const RigidTransform& moving_to_fixed, const Eigen::Vector3d& image_mm,
                            const Eigen::Vector3d& tracker_mm, double limit_mm, const std::string& tracker_frame) {
    if (!image_mm.allFinite() || !tracker_mm.allFinite()) {
        throw RegistrationRefused(RefusalReason::NON_FINITE_INPUT, "the verification landmark has a NaN or infinite coordinate");
    }
    if (!(limit_mm > 0.0) || !std::isfinite(limit_mm)) {
        throw RegistrationRefused(RefusalReason::INVALID_INPUT,
                                  "registration.max_verification_error_mm must be a positive number, got " + formatNumber(limit_mm));
    }
    LandmarkCheck c;
    c.image_mm = image_mm;
    c.mapped_mm = (moving_to_fixed * FramedPoint{tracker_frame, tracker_mm}).p;
    c.distance_mm = (c.mapped_mm - image_mm).norm();
    c.limit_mm = limit_mm;
    c.alarm = c.distance_mm > limit_mm;
    return c;
}

}  // namespace trident::registration
