#include "trident/registration/paired.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <algorithm>
#include <limits>
#include <numeric>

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

PairedResult registerPoints(const std::vector<Eigen::Vector3d>& fixed, const std::vector<Eigen::Vector3d>& moving,
                            const std::vector<Eigen::Vector3d>& targets, const PairedOptions& options,
                            const std::string& fixed_frame, const std::string& moving_frame) {
    if (!(options.fle_mm > 0.0) || !std::isfinite(options.fle_mm)) {
        throw RegistrationRefused(RefusalReason::INVALID_INPUT,
                                  "FLE must be a positive number of mm, got " + formatNumber(options.fle_mm));
    }
    if (!(options.outlier_factor > 0.0)) {
        throw RegistrationRefused(RefusalReason::INVALID_INPUT,
                                  "the outlier factor must be positive, got " + formatNumber(options.outlier_factor));
    }
    if (fixed.size() < 3 || moving.size() < 3) {
        throw RegistrationRefused(RefusalReason::TOO_FEW_POINTS,
                                  "need at least 3 fiducials, got " + std::to_string(std::min(fixed.size(), moving.size())) +
                                      (fixed.size() == moving.size() ? "" : " (" + std::to_string(fixed.size()) + " fixed, " +
                                                                                std::to_string(moving.size()) + " moving)"));
    }
    if (fixed.size() != moving.size()) {
        throw RegistrationRefused(RefusalReason::COUNT_MISMATCH,
                                  "the point sets differ in size: " + std::to_string(fixed.size()) + " fixed (" + fixed_frame +
                                      ") and " + std::to_string(moving.size()) + " moving (" + moving_frame + ")");
    }
    checkFinite(fixed, "fixed point");
    checkFinite(moving, "moving point");
    checkFinite(targets, "target");
    checkGeometry(fixed, fixed_frame, options.min_line_spread_mm);
    checkGeometry(moving, moving_frame, options.min_line_spread_mm);

    PairedResult result;
    const std::size_t n = fixed.size();
    result.correspondence.resize(n);
    std::iota(result.correspondence.begin(), result.correspondence.end(), 0);
    if (options.find_correspondence) {
        const double gate = std::max(1.0, 6.0 * options.fle_mm);
        const auto c = findCorrespondence(fixed, moving, gate, 2.0 * options.fle_mm);
        if (c.matched < 3) {
            throw RegistrationRefused(RefusalReason::NO_CORRESPONDENCE,
                                      "no consistent correspondence: at most " + std::to_string(c.matched) + " of " +
                                          std::to_string(n) + " fiducials agree in their mutual distances within " +
                                          formatNumber(gate) + " mm");
        }
        if (c.ambiguous) {
            throw RegistrationRefused(RefusalReason::AMBIGUOUS,
                                      "the correspondence is ambiguous: two different pairings fit with RMS " +
                                          formatNumber(c.rms_mm) + " and " + formatNumber(c.second_rms_mm) +
                                          " mm (the layout is nearly symmetric); give the points in the same order");
        }
        // Fixed points left unmatched (outliers beyond the gate) take the moving points left over,
        // nearest first, so that every fixed point has a partner and the outlier test can name it.
        std::vector<bool> used(n, false);
        for (int m : c.moving_index) {
            if (m >= 0) used[static_cast<std::size_t>(m)] = true;
        }
        std::vector<Eigen::Vector3d> f, mv;
        for (std::size_t i = 0; i < n; ++i) {
            if (c.moving_index[i] >= 0) {
                f.push_back(fixed[i]);
                mv.push_back(moving[static_cast<std::size_t>(c.moving_index[i])]);
            }
        }
        const Eigen::Isometry3d t = fit(f, mv);
        for (std::size_t i = 0; i < n; ++i) {
            int m = c.moving_index[i];
            if (m < 0) {
                double best = std::numeric_limits<double>::infinity();
                for (std::size_t j = 0; j < n; ++j) {
                    if (used[j]) continue;
                    const double d = (t * moving[j] - fixed[i]).norm();
                    if (d < best) {
                        best = d;
                        m = static_cast<int>(j);
                    }
                }
                used[static_cast<std::size_t>(m)] = true;
                result.warnings.push_back("fixed point " + std::to_string(i + 1) +
                                          " matched no moving point within the gate; paired with the leftover moving point " +
                                          std::to_string(m + 1));
            }
            result.correspondence[i] = m;
        }
    }
    std::vector<Eigen::Vector3d> paired(n);
    for (std::size_t i = 0; i < n; ++i) paired[i] = moving[static_cast<std::size_t>(result.correspondence[i])];

    const Eigen::Isometry3d t = fit(fixed, paired);
    result.moving_to_fixed = RigidTransform(moving_frame, fixed_frame, t);
    double sum2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double e = (t * paired[i] - fixed[i]).norm();
        result.fre_mm.push_back(e);
        sum2 += e * e;
    }
    result.fre_rms_mm = std::sqrt(sum2 / static_cast<double>(n));
    for (const auto& r : targets) result.predicted_tre_mm.push_back(tre(fixed, r, options.fle_mm));

    // Leave-one-out outlier test (see the header).
    if (n >= 4) {
        double worst = 0.0;
        int worst_i = -1;
        double worst_e = 0.0, worst_s = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            std::vector<Eigen::Vector3d> f, m;
            for (std::size_t j = 0; j < n; ++j) {
                if (j == i) continue;
                f.push_back(fixed[j]);
                m.push_back(paired[j]);
            }
            if (principalSpread(f)(1) < options.min_line_spread_mm || principalSpread(m)(1) < options.min_line_spread_mm) {
                continue;  // the others alone are collinear: fiducial i cannot be checked
            }
            const double e = (fit(f, m) * paired[i] - fixed[i]).norm();
            const double s = std::hypot(options.fle_mm, tre(f, fixed[i], options.fle_mm));
            if (e / s > worst) {
                worst = e / s;
                worst_i = static_cast<int>(i);
                worst_e = e;
                worst_s = s;
            }
        }
        if (worst_i >= 0 && worst > options.outlier_factor) {
            result.outlier = worst_i;
            result.outlier_reason = "fiducial " + std::to_string(worst_i + 1) + " (index " + std::to_string(worst_i) +
                                    ") is an outlier: it lies " + formatNumber(worst_e) + " mm from where the other " +
                                    std::to_string(n - 1) + " fiducials place it, " + formatNumber(worst) +
                                    " times the " + formatNumber(worst_s) + " mm that an FLE of " +
                                    formatNumber(options.fle_mm) + " mm explains (limit " +
                                    formatNumber(options.outlier_factor) + ")";
            result.warnings.push_back(result.outlier_reason);
        }
    } else {
        result.warnings.push_back("with 3 fiducials an outlier cannot be detected; use at least 4");
    }
    return result;
}

}  // namespace trident::registration
