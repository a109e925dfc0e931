// Rigid post-op -> pre-op registration: checks, masks, crops and quality (ITK runs in itk_bridge.cpp).
#include "trident/postop_evaluation/rigid.hpp"

#include <algorithm>
#include <cmath>

#include "itk_bridge.hpp"
#include "trident/postop_evaluation/refusal.hpp"
#include "volume_ops.hpp"

namespace trident::postop_evaluation {
namespace {

detail::PlainVolume plain(const Volume& v, const std::vector<unsigned char>& excluded) {
    detail::PlainVolume p;
    for (int d = 0; d < 3; ++d) {
        p.dims[d] = v.dims[d];
        p.spacing[d] = v.spacing[d];
        p.origin[d] = v.origin[d];
        for (int e = 0; e < 3; ++e) p.direction[3 * d + e] = v.direction(d, e);
    }
    p.voxels = v.voxels.data();
    p.excluded = excluded.data();
    return p;
}

Eigen::Isometry3d toEigen(const detail::PlainRigid& p) {
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) m.linear()(i, j) = p.matrix[3 * i + j];
        m.translation()[i] = p.offset[i];
    }
    return m;
}

detail::PlainRigid toPlain(const Eigen::Isometry3d& m) {
    detail::PlainRigid p;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) p.matrix[3 * i + j] = m.linear()(i, j);
        p.offset[i] = m.translation()[i];
    }
    return p;
}

// Bone weight for the moments: clamp(HU - 200, 0, 1000), 0 under the metal mask.
std::vector<float> boneWeight(const Volume& v, const std::vector<unsigned char>& metal) {
    std::vector<float> w(v.voxels.size());
    for (std::size_t i = 0; i < w.size(); ++i) {
        w[i] = metal[i] ? 0.0f : static_cast<float>(std::clamp(v.voxels[i] - 200.0, 0.0, 1000.0));
    }
    return w;
}

// Fraction of the unmasked post-op voxels (every 4th along each axis) that `m` maps into the pre-op grid.
double overlap(const Volume& postop, const std::vector<unsigned char>& metal, const Volume& preop,
               const Eigen::Isometry3d& m) {
    std::size_t total = 0, in = 0;
    for (int k = 0; k < postop.dims.z(); k += 4)
        for (int j = 0; j < postop.dims.y(); j += 4)
            for (int i = 0; i < postop.dims.x(); i += 4) {
                const std::size_t idx = static_cast<std::size_t>(i) +
                                        static_cast<std::size_t>(postop.dims.x()) *
                                            (static_cast<std::size_t>(j) + static_cast<std::size_t>(postop.dims.y()) *
                                                                               static_cast<std::size_t>(k));
                if (metal[idx]) continue;
                ++total;
                in += detail::inside(preop, m * detail::toPoint(postop, Eigen::Vector3d(i, j, k)));
            }
    return total ? static_cast<double>(in) / static_cast<double>(total) : 0.0;
}

void validate(const Volume& preop, const Volume& postop, const Eigen::Vector3d& site, const RigidOptions& o) {
    for (const Volume* v : {&preop, &postop}) {
        if (v->dims.minCoeff() < 8 || v->voxels.size() != static_cast<std::size_t>(v->dims.prod()) ||
            !(v->spacing.minCoeff() > 0.0)) {
            throw EvaluationRefused(RefusalReason::INVALID_INPUT, std::string("The ") + (v == &preop ? "pre-op" : "post-op") +
                                                     " volume is empty or malformed (at least 8 voxels per axis are needed).");
        }
    }
    if (!site.allFinite()) throw EvaluationRefused(RefusalReason::INVALID_INPUT, "The planned site is not a finite point.");
    const auto levels = o.shrink_factors.size();
    if (levels == 0 || o.smoothing_sigmas_mm.size() != levels ||
        std::any_of(o.shrink_factors.begin(), o.shrink_factors.end(), [](int f) { return f < 1; })) {
        throw EvaluationRefused(RefusalReason::INVALID_INPUT,
               "The registration needs one shrink factor (>= 1) and one smoothing sigma per level.");
    }
    if (!(o.sampling_fraction > 0.0 && o.sampling_fraction <= 1.0) || o.histogram_bins < 8 || o.max_iterations < 1 ||
        !(o.learning_rate_mm > 0.0) || !(o.min_step_mm > 0.0)) {
        throw EvaluationRefused(RefusalReason::INVALID_INPUT,
               "The registration options are out of range (sampling fraction in (0, 1], at least 8 histogram bins, "
               "positive iterations, learning rate and minimum step).");
    }
    if (o.initial_postop_to_preop &&
        (o.initial_postop_to_preop->from() != kPostopFrame || o.initial_postop_to_preop->to() != frames::kImage)) {
        throw EvaluationRefused(RefusalReason::INVALID_INPUT, "The initial transform must map '" + std::string(kPostopFrame) +
                                                 "' to 'image', not " + o.initial_postop_to_preop->describe() + ".");
    }
}

}  // namespace

RigidResult registerRigid(const Volume& preop, const Volume& postop, const Eigen::Vector3d& preop_site_mm,
                          const RigidOptions& options) {
    validate(preop, postop, preop_site_mm, options);
    const std::vector<Eigen::Vector3d> box = detail::cornersAndCentre(postop);
    const Eigen::Vector3d fov_centre = box.back();
    double fov_half = 0.0;
    for (int d = 0; d < 3; ++d) fov_half = std::max(fov_half, 0.5 * (postop.dims[d] - 1) * postop.spacing[d]);

    const Volume moving = detail::crop(preop, preop_site_mm, Eigen::Vector3d::Constant(fov_half + options.preop_margin_mm));
    if (moving.dims.minCoeff() < 8) {
        throw EvaluationRefused(RefusalReason::SMALL_OVERLAP, "The planned site (" + detail::num(preop_site_mm.x()) + ", " +
                                                 detail::num(preop_site_mm.y()) + ", " + detail::num(preop_site_mm.z()) +
                                                 ") mm lies outside the pre-op volume.");
    }
    const std::vector<unsigned char> fixed_metal = detail::metalMask(postop, options.metal_hu, options.metal_margin_mm);
    const std::vector<unsigned char> moving_metal = detail::metalMask(moving, options.metal_hu, options.metal_margin_mm);
    const detail::PlainVolume fixed_plain = plain(postop, fixed_metal), moving_plain = plain(moving, moving_metal);

    Eigen::Isometry3d initial;
    if (options.initial_postop_to_preop) {
        initial = options.initial_postop_to_preop->matrix();
    } else {
        const Volume moments_crop = detail::crop(preop, preop_site_mm, Eigen::Vector3d::Constant(fov_half));
        const std::vector<unsigned char> crop_metal = detail::metalMask(moments_crop, options.metal_hu, options.metal_margin_mm);
        initial = toEigen(detail::momentsInitialisation(fixed_plain, boneWeight(postop, fixed_metal),
                                                        plain(moments_crop, crop_metal), boneWeight(moments_crop, crop_metal)));
    }

    RigidResult result;
    result.quality.initial_overlap = overlap(postop, fixed_metal, moving, initial);
    if (result.quality.initial_overlap < options.min_overlap) {
        throw EvaluationRefused(RefusalReason::SMALL_OVERLAP,
               "The post-op scan overlaps the pre-op scan around the plan by " +
                   detail::num(100.0 * result.quality.initial_overlap) + " % of its field of view at the start, below the " +
                   detail::num(100.0 * options.min_overlap) + " % needed to register them.");
    }

    detail::ItkSettings settings;
    settings.histogram_bins = options.histogram_bins;
    settings.sampling_fraction = options.sampling_fraction;
    settings.seed = options.seed;
    settings.shrink_factors = options.shrink_factors;
    settings.smoothing_sigmas_mm = options.smoothing_sigmas_mm;
    settings.learning_rate = options.learning_rate_mm;
    settings.min_step = options.min_step_mm;
    settings.max_iterations = options.max_iterations;
    for (int d = 0; d < 3; ++d) settings.rotation_centre[d] = fov_centre[d];

    // One multi-resolution run from `start_at`: the transform, its quality, and where its last level began.
    struct Run {
        Eigen::Isometry3d transform, last_level_start;
        detail::ItkOutcome outcome;
        double last_level_motion_mm = 0.0;
    };
    const auto register_from = [&](const Eigen::Isometry3d& start_at, std::uint32_t seed) {
        detail::ItkSettings s = settings;
        s.seed = seed;
        Run r;
        r.outcome = detail::registerItk(fixed_plain, moving_plain, toPlain(start_at), s);
        if (!r.outcome.error.empty()) {
            throw EvaluationRefused(RefusalReason::SMALL_OVERLAP, "The registration stopped because too few sample points of the post-op "
                                                 "scan map into the pre-op scan (" + r.outcome.error + ").");
        }
        r.transform = toEigen(r.outcome.transform);
        r.last_level_start = toEigen(r.outcome.last_level_start);
        for (const auto& p : box) {
            r.last_level_motion_mm = std::max(r.last_level_motion_mm, (r.transform * p - r.last_level_start * p).norm());
        }
        return r;
    };
    const auto distance = [&](const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
        double d = 0.0;
        for (const auto& p : box) d = std::max(d, (a * p - b * p).norm());
        return d;
    };
    Run run = register_from(initial, options.seed);
    const double first_jump_mm = run.last_level_motion_mm;
    if (run.last_level_motion_mm > options.max_last_level_motion_mm) {
        // The coarse levels and the full resolution disagree: run again from each answer. Two runs that end
        // in one place, neither jumping, are a trustworthy optimum; anything else stays a jump.
        const Run from_coarse = register_from(run.last_level_start, options.seed + 1);
        const Run from_fine = register_from(run.transform, options.seed + 2);
        result.quality.restarts = 2;
        result.quality.restart_disagreement_mm = distance(from_coarse.transform, from_fine.transform);
        const bool agree = result.quality.restart_disagreement_mm <= options.max_last_level_motion_mm / 3.0;
        const bool settled = std::max(from_coarse.last_level_motion_mm, from_fine.last_level_motion_mm) <=
                             options.max_last_level_motion_mm;
        if (agree && settled) {
            run = from_coarse.outcome.metric <= from_fine.outcome.metric ? from_coarse : from_fine;
        }
    }

    const Eigen::Isometry3d& m = run.transform;
    result.postop_to_preop = RigidTransform(kPostopFrame, frames::kImage, m);
    result.metric = run.outcome.metric;
    result.quality.level_metrics = run.outcome.level_metrics;
    result.quality.level_iterations = run.outcome.level_iterations;
    for (const int n : run.outcome.level_iterations) result.iterations += n;
    result.quality.stop_condition = run.outcome.stop_condition;
    result.quality.converged = run.outcome.converged;
    result.quality.last_level_motion_mm = run.last_level_motion_mm;
    result.quality.overlap = overlap(postop, fixed_metal, moving, m);

    if (result.quality.overlap < options.min_overlap) {
        throw EvaluationRefused(RefusalReason::SMALL_OVERLAP, "After registering, the post-op scan overlaps the pre-op scan around the plan by " +
                                                 detail::num(100.0 * result.quality.overlap) + " % of its field of view, below the " +
                                                 detail::num(100.0 * options.min_overlap) + " % needed.");
    }
    if (!result.quality.converged) {
        throw EvaluationRefused(RefusalReason::NOT_CONVERGED, "The registration did not converge: its last level stopped after " +
                                                 std::to_string(run.outcome.level_iterations.back()) + " iterations (" +
                                                 result.quality.stop_condition + ").");
    }
    if (result.quality.last_level_motion_mm > options.max_last_level_motion_mm) {
        throw EvaluationRefused(RefusalReason::LEVEL_JUMP,
               "The registration jumped by " + detail::num(first_jump_mm) + " mm at its last, full-resolution level, "
               "more than the " + detail::num(options.max_last_level_motion_mm) +
               " mm a converged coarse level allows, and two runs restarted from the coarse and the fine answer "
               "ended " + detail::num(result.quality.restart_disagreement_mm) +
               " mm apart; the match is not trustworthy.");
    }
    if (result.metric > options.max_metric) {
        throw EvaluationRefused(RefusalReason::POOR_METRIC, "The registered scans match poorly: mutual information " +
                                               detail::num(-result.metric) + " is below the " +
                                               detail::num(-options.max_metric) +
                                               " required (another patient, or a wrong start?).");
    }
    return result;
}

}  // namespace trident::postop_evaluation
