#include "trident/planning/plan.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "trident/planning/volume_sampling.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::planning {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMaxRayMm = 10.0;

std::string fmt(double v, int precision = 2) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(precision) << v;
    return s.str();
}

std::string point(const Eigen::Vector3d& p) {
    return "[" + fmt(p.x(), 1) + ", " + fmt(p.y(), 1) + ", " + fmt(p.z(), 1) + "]";
}

std::string seriesLabel(const std::string& uid) { return uid.empty() ? "(none)" : uid; }

void requireInside(const trident::Volume& volume, const Eigen::Vector3d& p, const std::string& what) {
    if (!insideVolume(volume, p)) {
        const Eigen::Vector3d lo = indexToLps(volume, Eigen::Vector3d::Constant(-0.5));
        const Eigen::Vector3d hi = indexToLps(volume, (volume.dims.cast<double>().array() - 0.5).matrix());
        throw ConfigError("plan: " + what, "the point " + point(p) + " mm lies outside the volume of series " +
                                                seriesLabel(volume.series_uid) + " (corners " + point(lo) + " and " +
                                                point(hi) + " mm)");
    }
}

void requireImplant(const trident::ImplantPlan& plan) {
    if (!(plan.implant.diameter_mm > 0) || !(plan.implant.length_mm > 0) || !std::isfinite(plan.implant.diameter_mm) ||
        !std::isfinite(plan.implant.length_mm)) {
        throw ConfigError("plan: /implant", "the implant needs a diameter and a length > 0 mm");
    }
    if (!plan.entry_mm.allFinite() || !plan.apex_mm.allFinite())
        throw ConfigError("plan", "entry and apex must be finite points");
    if ((plan.apex_mm - plan.entry_mm).norm() < 1.0)
        throw ConfigError("plan: /apex_mm", "the apex must lie at least 1 mm from the entry");
}

bool isBone(const std::optional<double>& hu, double bone_hu) { return hu && *hu >= bone_hu; }

// Distance along `dir` from `p0` (in bone) to where HU first drops below bone_hu, refined by
// bisection; kMaxRayMm when bone goes on that far.
double boneRun(const trident::Volume& volume, const Eigen::Vector3d& p0, const Eigen::Vector3d& dir, double bone_hu,
               double step) {
    double s = 0.0;
    while (s < kMaxRayMm) {
        const double next = std::min(s + step, kMaxRayMm);
        if (!isBone(sampleHu(volume, p0 + next * dir), bone_hu)) {
            double lo = s, hi = next;
            for (int i = 0; i < 6; ++i) {
                const double mid = 0.5 * (lo + hi);
                (isBone(sampleHu(volume, p0 + mid * dir), bone_hu) ? lo : hi) = mid;
            }
            return 0.5 * (lo + hi);
        }
        s = next;
    }
    return kMaxRayMm;
}

trident::Finding distanceFinding(const std::string& name, const std::string& what, double d, double margin) {
    trident::Finding f{name, "info", "", d};
    if (d < 0) {
        f.severity = "error";
        f.message = "the implant intrudes " + fmt(-d) + " mm into " + what;
    } else if (d < margin) {
        f.severity = "warning";
        f.message = fmt(d) + " mm to " + what + ", under the " + fmt(margin, 1) + " mm margin";
    } else {
        f.message = fmt(d) + " mm to " + what + " (margin " + fmt(margin, 1) + " mm)";
    }
    return f;
}

}  // namespace

SafetyMargins readMargins(const config::JsonReader& node) {
    node.expectObject({"nerve_mm", "tooth_mm", "implant_mm", "bone_hu", "min_bone_coverage", "min_bone_thickness_mm"});
    SafetyMargins m;
    m.nerve_mm = node.optionalNumber("nerve_mm", m.nerve_mm, 0.0, 20.0);
    m.tooth_mm = node.optionalNumber("tooth_mm", m.tooth_mm, 0.0, 20.0);
    m.implant_mm = node.optionalNumber("implant_mm", m.implant_mm, 0.0, 20.0);
    m.bone_hu = node.optionalNumber("bone_hu", m.bone_hu, -1000.0, 4000.0);
    m.min_bone_coverage = node.optionalNumber("min_bone_coverage", m.min_bone_coverage, 0.0, 1.0);
    m.min_bone_thickness_mm = node.optionalNumber("min_bone_thickness_mm", m.min_bone_thickness_mm, 0.0, 10.0);
    return m;
}

nlohmann::json marginsToJson(const SafetyMargins& m) {
    return {{"nerve_mm", m.nerve_mm},
            {"tooth_mm", m.tooth_mm},
            {"implant_mm", m.implant_mm},
            {"bone_hu", m.bone_hu},
            {"min_bone_coverage", m.min_bone_coverage},
            {"min_bone_thickness_mm", m.min_bone_thickness_mm}};
}

trident::ImplantPlan makePlan(const trident::Volume& volume, const ImplantLibraryEntry& implant, Eigen::Vector3d entry,
                              Eigen::Vector3d apex) {
    validateVolume(volume);
    if (!entry.allFinite() || !apex.allFinite()) throw ConfigError("plan", "entry and apex must be finite points");
    const Eigen::Vector3d d = apex - entry;
    if (d.norm() < 1e-6) throw ConfigError("plan: /apex_mm", "the apex coincides with the entry: no implant axis");
    trident::ImplantPlan plan;
    plan.series_uid = volume.series_uid;
    plan.implant = implant.spec;
    plan.entry_mm = entry;
    plan.apex_mm = entry + d.normalized() * implant.spec.length_mm;
    requireImplant(plan);
    requireInside(volume, plan.entry_mm, "/entry_mm");
    requireInside(volume, plan.apex_mm, "/apex_mm");
    return plan;
}

void requireSameSeries(const trident::ImplantPlan& plan, const trident::Volume& volume) {
    if (volume.series_uid.empty())
        throw ConfigError("volume", "has no series UID, so no plan can be bound to it (plan series " +
                                        seriesLabel(plan.series_uid) + ")");
    if (plan.series_uid != volume.series_uid) {
        throw ConfigError("plan: /series_uid", "the plan belongs to series " + seriesLabel(plan.series_uid) +
                                                   ", but the volume is series " + volume.series_uid +
                                                   "; a plan is only checked in its own series");
    }
}

Cylinder implantCylinder(const trident::ImplantPlan& plan) {
    return {plan.entry_mm, plan.apex_mm, 0.5 * plan.implant.diameter_mm};
}

double nerveDistanceMm(const trident::ImplantPlan& plan, const Anatomy& anatomy) {
    return tubeDistance(implantCylinder(plan), anatomy.nerve_canal_mm, anatomy.nerve_canal_radius_mm);
}

double toothDistanceMm(const trident::ImplantPlan& plan, const Anatomy::Tooth& tooth) {
    return tubeDistance(implantCylinder(plan), {tooth.crown_mm, tooth.apex_mm}, tooth.radius_mm);
}

double implantDistanceMm(const trident::ImplantPlan& plan, const trident::ImplantPlan& other) {
    return tubeDistance(implantCylinder(plan), {other.entry_mm, other.apex_mm}, 0.5 * other.implant.diameter_mm);
}

BoneCoverage boneCoverage(const trident::Volume& volume, const trident::ImplantPlan& plan, double bone_hu) {
    validateVolume(volume);
    requireImplant(plan);
    const Eigen::Vector3d axis = plan.apex_mm - plan.entry_mm;
    const double length = axis.norm();
    const Eigen::Vector3d u = axis / length;
    Eigen::Vector3d e1, e2;
    perpendicularBasis(u, e1, e2);
    const double h = std::clamp(volume.spacing.minCoeff(), 0.1, 0.5);
    const double r = 0.5 * plan.implant.diameter_mm, shell = r + kCoverageShellMm;

    BoneCoverage out;
    int in_bone = 0;
    const auto count = [&](const Eigen::Vector3d& p) {
        ++out.samples;
        if (isBone(sampleHu(volume, p), bone_hu)) ++in_bone;
    };
    const int n_t = std::max(1, static_cast<int>(std::ceil(length / h)));
    out.min_thickness_mm = kMaxRayMm;
    const double ray_step = std::min(0.1, 0.5 * h);
    for (const double radius : {r, shell}) {
        const int n_theta = std::max(8, static_cast<int>(std::ceil(2 * std::numbers::pi * radius / h)));
        for (int k = 0; k < n_t; ++k) {
            const double t = (k + 0.5) * length / n_t;
            for (int j = 0; j < n_theta; ++j) {
                const double theta = 2 * std::numbers::pi * j / n_theta;
                const Eigen::Vector3d n = std::cos(theta) * e1 + std::sin(theta) * e2;
                const Eigen::Vector3d p = plan.entry_mm + t * u + radius * n;
                count(p);
                if (radius == r) {  // bone thickness along the outward normal of the wall
                    const double thick =
                        isBone(sampleHu(volume, p), bone_hu) ? boneRun(volume, p, n, bone_hu, ray_step) : 0.0;
                    if (thick < out.min_thickness_mm) {
                        out.min_thickness_mm = thick;
                        out.min_thickness_depth_mm = t;
                    }
                }
            }
        }
    }
    // The apex face and the shell's face below it, on a square grid of step h.
    for (const auto& [radius, t] : {std::pair{r, length}, std::pair{shell, length + kCoverageShellMm}}) {
        const int n = static_cast<int>(std::ceil(radius / h));
        for (int a = -n; a < n; ++a) {
            for (int b = -n; b < n; ++b) {
                const double x = (a + 0.5) * h, y = (b + 0.5) * h;
                if (x * x + y * y <= radius * radius) count(plan.entry_mm + t * u + x * e1 + y * e2);
            }
        }
    }
    out.fraction = out.samples > 0 ? static_cast<double>(in_bone) / out.samples : 0.0;
    const auto apex = sampleHu(volume, plan.apex_mm);
    out.apex_hu = apex.value_or(-1000.0);
    out.bone_beyond_apex_mm = isBone(apex, bone_hu) ? boneRun(volume, plan.apex_mm, u, bone_hu, ray_step) : 0.0;
    return out;
}

trident::ImplantPlan checkPlan(const trident::Volume& volume, trident::ImplantPlan plan, const Anatomy& anatomy,
                               const SafetyMargins& margins) {
    requireSameSeries(plan, volume);
    validateVolume(volume);
    requireImplant(plan);
    requireInside(volume, plan.entry_mm, "/entry_mm");
    requireInside(volume, plan.apex_mm, "/apex_mm");
    plan.findings.clear();
    auto& out = plan.findings;

    out.push_back({"series", "info", "planned in series " + volume.series_uid, kNaN});

    const double length = (plan.apex_mm - plan.entry_mm).norm();
    const double mismatch = length - plan.implant.length_mm;
    trident::Finding len{"implant_length", "info",
                         "entry to apex " + fmt(length) + " mm, catalogue length " + fmt(plan.implant.length_mm) + " mm",
                         mismatch};
    if (std::abs(mismatch) > kLengthToleranceMm) {
        len.severity = "warning";
        len.message += ": differs by " + fmt(mismatch) + " mm (tolerance " + fmt(kLengthToleranceMm, 1) + " mm)";
    }
    out.push_back(len);

    if (anatomy.nerve_canal_mm.empty()) {
        out.push_back({"nerve_distance", "warning", "no nerve canal traced in the anatomy; distance not checked", kNaN});
    } else {
        out.push_back(distanceFinding("nerve_distance", "the nerve canal", nerveDistanceMm(plan, anatomy),
                                      margins.nerve_mm));
    }

    // Neighbours: everything within kNeighbourRangeMm, and always the nearest one.
    const auto neighbours = [](std::vector<std::pair<double, std::size_t>> d) {
        std::sort(d.begin(), d.end());
        std::vector<std::pair<double, std::size_t>> keep;
        for (std::size_t i = 0; i < d.size(); ++i) {
            if (i == 0 || d[i].first < kNeighbourRangeMm) keep.push_back(d[i]);
        }
        return keep;
    };
    std::vector<std::pair<double, std::size_t>> teeth;
    for (std::size_t i = 0; i < anatomy.teeth.size(); ++i) teeth.emplace_back(toothDistanceMm(plan, anatomy.teeth[i]), i);
    if (teeth.empty()) out.push_back({"tooth_distance", "info", "no teeth in the anatomy", kNaN});
    for (const auto& [d, i] : neighbours(teeth)) {
        out.push_back(distanceFinding("tooth_distance", "tooth " + std::to_string(anatomy.teeth[i].fdi), d,
                                      margins.tooth_mm));
    }

    std::vector<std::pair<double, std::size_t>> implants;
    for (std::size_t i = 0; i < anatomy.other_implants.size(); ++i) {
        const auto& other = anatomy.other_implants[i];
        if (other.series_uid != plan.series_uid) {
            throw ConfigError("anatomy: /other_implants/" + std::to_string(i) + "/series_uid",
                              "the implant belongs to series " + seriesLabel(other.series_uid) +
                                  ", the plan to series " + plan.series_uid);
        }
        implants.emplace_back(implantDistanceMm(plan, other), i);
    }
    if (implants.empty()) out.push_back({"implant_distance", "info", "no other implants planned", kNaN});
    for (const auto& [d, i] : neighbours(implants)) {
        const auto& other = anatomy.other_implants[i];
        out.push_back(distanceFinding("implant_distance",
                                      "implant " + other.implant.id + " at " + point(other.entry_mm) + " mm", d,
                                      margins.implant_mm));
    }

    const BoneCoverage bone = boneCoverage(volume, plan, margins.bone_hu);
    trident::Finding cov{"bone_coverage", "info",
                         fmt(100 * bone.fraction, 1) + "% of " + std::to_string(bone.samples) +
                             " samples on the implant and its " + fmt(kCoverageShellMm, 1) + " mm shell at >= " +
                             fmt(margins.bone_hu, 0) + " HU; minimum bone thickness " + fmt(bone.min_thickness_mm) +
                             " mm at " + fmt(bone.min_thickness_depth_mm, 1) + " mm below the platform",
                         bone.fraction};
    if (bone.fraction < margins.min_bone_coverage) {
        cov.severity = "warning";
        cov.message += "; under the " + fmt(100 * margins.min_bone_coverage, 0) + "% minimum";
    }
    out.push_back(cov);
    trident::Finding thick{"bone_thickness", "info",
                           "minimum bone thickness around the implant " + fmt(bone.min_thickness_mm) + " mm, at " +
                               fmt(bone.min_thickness_depth_mm, 1) + " mm below the platform",
                           bone.min_thickness_mm};
    if (bone.min_thickness_mm < margins.min_bone_thickness_mm) {
        thick.severity = "warning";
        thick.message += "; under the " + fmt(margins.min_bone_thickness_mm, 1) + " mm minimum";
    }
    out.push_back(thick);
    trident::Finding apex{"apex_in_bone", "info",
                          "apex at " + fmt(bone.apex_hu, 0) + " HU, " + fmt(bone.bone_beyond_apex_mm, 1) +
                              " mm of bone beyond it along the axis",
                          bone.bone_beyond_apex_mm};
    if (bone.apex_hu < margins.bone_hu) {
        apex.severity = "error";
        apex.message = "the apex is not in bone (" + fmt(bone.apex_hu, 0) + " HU, under " + fmt(margins.bone_hu, 0) +
                       " HU)";
    }
    out.push_back(apex);
    return plan;
}

const trident::Finding* findFinding(const trident::ImplantPlan& plan, const std::string& name) {
    for (const auto& f : plan.findings) {
        if (f.name == name) return &f;
    }
    return nullptr;
}

std::string worstSeverity(const trident::ImplantPlan& plan) {
    std::string worst = "info";
    for (const auto& f : plan.findings) {
        if (f.severity == "error") return "error";
        if (f.severity == "warning") worst = "warning";
    }
    return worst;
}

}  // namespace trident::planning
