#include "trident/tool_identification/tool_set_validation.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>

namespace trident::tool_identification {

namespace {

using DistMatrix = std::vector<std::vector<double>>;

DistMatrix distances(const ToolDefinition& t) {
    const std::size_t n = t.markers.size();
    DistMatrix d(n, std::vector<double>(n, 0.0));
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j) d[i][j] = (t.markers[i] - t.markers[j]).norm();
    return d;
}

std::string twoDecimals(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", v);
    return buf;
}

std::string tuple(const std::vector<int>& v) {
    std::string s = "(";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    return s + ")";
}

std::string quoted(const std::string& s) {
    return "'" + s + "'";
}

struct Relabelling {
    std::vector<int> from;  // markers of tool A (ascending)
    std::vector<int> to;    // the markers of tool B they can be taken for
};

// Depth-first search for k markers of A (a subset) and k distinct markers of B (ordered) whose
// distances agree within the margin. With same == true (A is B) the identity is excluded.
class RelabelSearch {
public:
    RelabelSearch(const DistMatrix& a, const DistMatrix& b, std::size_t k, double margin, bool same)
        : a_(a), b_(b), k_(k), margin_(margin), same_(same), used_(b.size(), false) {}

    std::optional<Relabelling> run() {
        if (k_ == 0 || k_ > a_.size() || k_ > b_.size()) return std::nullopt;
        subset_.clear();
        chooseSubset(0);
        return found_;
    }
    bool exhausted() const { return steps_ > kBudget; }

private:
    static constexpr std::size_t kBudget = 5'000'000;

    bool chooseSubset(std::size_t start) {
        if (subset_.size() == k_) {
            tuple_.clear();
            return assign();
        }
        for (std::size_t i = start; i < a_.size(); ++i) {
            subset_.push_back(static_cast<int>(i));
            if (chooseSubset(i + 1)) return true;
            subset_.pop_back();
            if (exhausted()) return false;
        }
        return false;
    }

    bool assign() {
        const std::size_t depth = tuple_.size();
        if (depth == k_) {
            if (same_ && tuple_ == subset_) return false;
            found_ = Relabelling{subset_, tuple_};
            return true;
        }
        for (std::size_t q = 0; q < b_.size(); ++q) {
            if (used_[q]) continue;
            if (++steps_ > kBudget) return false;
            bool ok = true;
            for (std::size_t j = 0; j < depth && ok; ++j) {
                const double da = a_[static_cast<std::size_t>(subset_[j])][static_cast<std::size_t>(subset_[depth])];
                const double db = b_[static_cast<std::size_t>(tuple_[j])][q];
                ok = std::abs(da - db) <= margin_;
            }
            if (!ok) continue;
            used_[q] = true;
            tuple_.push_back(static_cast<int>(q));
            if (assign()) return true;
            tuple_.pop_back();
            used_[q] = false;
        }
        return false;
    }

    const DistMatrix& a_;
    const DistMatrix& b_;
    std::size_t k_;
    double margin_;
    bool same_;
    std::vector<bool> used_;
    std::vector<int> subset_;
    std::vector<int> tuple_;
    std::optional<Relabelling> found_;
    std::size_t steps_ = 0;
};

// "d(0,1) = 60.00 mm as d(0,2) = 60.10 mm, ..." for the pairs whose labels change.
std::string describePairs(const Relabelling& r, const DistMatrix& a, const DistMatrix& b, bool same) {
    std::string s;
    double worst = 0.0;
    for (std::size_t i = 0; i < r.from.size(); ++i) {
        for (std::size_t j = i + 1; j < r.from.size(); ++j) {
            const int fi = r.from[i], fj = r.from[j], ti = r.to[i], tj = r.to[j];
            const bool unchanged = same && std::min(fi, fj) == std::min(ti, tj) && std::max(fi, fj) == std::max(ti, tj);
            const double da = a[static_cast<std::size_t>(fi)][static_cast<std::size_t>(fj)];
            const double db = b[static_cast<std::size_t>(ti)][static_cast<std::size_t>(tj)];
            worst = std::max(worst, std::abs(da - db));
            if (unchanged) continue;
            if (!s.empty()) s += ", ";
            s += "d(" + std::to_string(fi) + "," + std::to_string(fj) + ") = " + twoDecimals(da) + " mm taken for d(" +
                 std::to_string(ti) + "," + std::to_string(tj) + ") = " + twoDecimals(db) + " mm";
        }
    }
    return s + "; largest difference " + twoDecimals(worst) + " mm";
}

std::size_t identificationCount(std::size_t n, bool allow_partial) {
    return (allow_partial && n >= 4) ? n - 1 : n;
}

// Empty when the definition is well-formed.
std::vector<std::string> definitionProblems(const ToolDefinition& t, double margin, const ValidationOptions& o) {
    std::vector<std::string> p;
    const std::string name = quoted(t.name);
    if (t.name.empty()) p.push_back("a tool has an empty name");
    if (t.markers.size() < 3) {
        p.push_back("tool " + name + " has " + std::to_string(t.markers.size()) + " markers; a pose needs at least 3");
        return p;
    }
    if (t.markers.size() > o.max_markers) {
        p.push_back("tool " + name + " has " + std::to_string(t.markers.size()) + " markers, more than the " +
                    std::to_string(o.max_markers) + " supported");
        return p;
    }
    for (std::size_t i = 0; i < t.markers.size(); ++i) {
        if (!t.markers[i].allFinite()) {
            p.push_back("tool " + name + ": marker " + std::to_string(i) + " is not finite");
            return p;
        }
    }
    if (!(t.max_fre_mm > 0.0) || !std::isfinite(t.max_fre_mm))
        p.push_back("tool " + name + ": max_fre_mm must be a positive number");
    if (t.tip && !t.tip->allFinite()) p.push_back("tool " + name + ": tip is not finite");
    if (t.axis && (!t.axis->allFinite() || !(t.axis->norm() > 1e-9)))
        p.push_back("tool " + name + ": axis is zero or not finite");

    const double min_sep = std::max(o.min_marker_separation_mm, margin);
    for (std::size_t i = 0; i < t.markers.size(); ++i) {
        for (std::size_t j = i + 1; j < t.markers.size(); ++j) {
            const double d = (t.markers[i] - t.markers[j]).norm();
            if (d < min_sep)
                p.push_back("tool " + name + ": markers " + std::to_string(i) + " and " + std::to_string(j) + " are " +
                            twoDecimals(d) + " mm apart, less than " + twoDecimals(min_sep) + " mm");
        }
    }
    // Collinearity: largest distance of a marker from the principal axis.
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& m : t.markers) c += m;
    c /= static_cast<double>(t.markers.size());
    Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
    for (const auto& m : t.markers) s += (m - c) * (m - c).transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(s, Eigen::ComputeFullU);
    const Eigen::Vector3d axis = svd.matrixU().col(0);
    double off = 0.0;
    for (const auto& m : t.markers) off = std::max(off, ((m - c) - (m - c).dot(axis) * axis).norm());
    if (off < min_sep)
        p.push_back("tool " + name + ": the markers are (nearly) collinear (largest offset from their line " +
                    twoDecimals(off) + " mm, less than " + twoDecimals(min_sep) + " mm): rotation about the line is undetermined");
    return p;
}

}  // namespace

std::vector<std::string> ToolSetValidation::reasonMessages() const {
    std::vector<std::string> out;
    for (const auto& r : reasons) out.push_back(r.message);
    return out;
}

double separabilityMargin(double tolerance_mm, const ValidationOptions& options) {
    return 2.0 * std::max(tolerance_mm, 0.0) + std::max(options.safety_margin_mm, 0.0);
}

ToolSetValidation validateToolSet(const std::vector<ToolDefinition>& tools, double tolerance_mm,
                                  const ValidationOptions& options) {
    ToolSetValidation v;
    const double margin = separabilityMargin(tolerance_mm, options);
    v.separability_margin_mm = margin;
    std::set<std::string> refused;
    auto refuse = [&](IssueKind kind, const std::string& tool, const std::string& other, std::string msg) {
        v.reasons.push_back({kind, tool, other, std::move(msg)});
        refused.insert(tool);
        if (!other.empty()) refused.insert(other);
    };
    if (!std::isfinite(tolerance_mm) || tolerance_mm < 0.0)
        refuse(IssueKind::INVALID_DEFINITION, "", "", "the tolerance must be a non-negative number");

    // Well-formedness, names.
    std::vector<bool> usable(tools.size(), false);
    std::set<std::string> names;
    for (std::size_t t = 0; t < tools.size(); ++t) {
        const auto problems = definitionProblems(tools[t], margin, options);
        for (const auto& p : problems) refuse(IssueKind::INVALID_DEFINITION, tools[t].name, "", p);
        if (!tools[t].name.empty() && !names.insert(tools[t].name).second)
            refuse(IssueKind::INVALID_DEFINITION, tools[t].name, "",
                   "two tools are named " + quoted(tools[t].name) + "; names must be unique (they are frame names)");
        usable[t] = problems.empty();
    }

    std::vector<DistMatrix> dist(tools.size());
    for (std::size_t t = 0; t < tools.size(); ++t)
        if (usable[t]) dist[t] = distances(tools[t]);

    // Within each tool.
    for (std::size_t t = 0; t < tools.size(); ++t) {
        if (!usable[t]) continue;
        const auto& tool = tools[t];
        const auto& d = dist[t];
        const std::size_t n = tool.markers.size();
        const std::string name = quoted(tool.name);
        bool symmetric = false;
        RelabelSearch full(d, d, n, margin, true);
        if (auto r = full.run()) {
            symmetric = true;
            refuse(IssueKind::SYMMETRIC, tool.name, "",
                   "tool " + name + " is (nearly) symmetric: markers " + tuple(r->from) + " can be relabelled " +
                       tuple(r->to) + " with every inter-marker distance within the separability margin " +
                       twoDecimals(margin) + " mm (" + describePairs(*r, d, d, true) +
                       "); the marker correspondence and the pose are ambiguous");
        } else if (full.exhausted()) {
            refuse(IssueKind::INVALID_DEFINITION, tool.name, "",
                   "tool " + name + ": the symmetry check exceeded its search bound");
        }
        const std::size_t k = identificationCount(n, options.allow_partial);
        if (!symmetric && k < n) {
            RelabelSearch partial(d, d, k, margin, true);
            if (auto r = partial.run()) {
                std::string msg = "tool " + name + ": with one marker hidden, markers " + tuple(r->from) +
                                  " can be relabelled " + tuple(r->to) + " within the separability margin " +
                                  twoDecimals(margin) + " mm (" + describePairs(*r, d, d, true) +
                                  "); identification with a hidden marker is not robust";
                if (options.refuse_partial_ambiguity)
                    refuse(IssueKind::PARTIAL_SYMMETRY, tool.name, "", std::move(msg));
                else
                    v.warnings.push_back({IssueKind::PARTIAL_SYMMETRY, tool.name, "", std::move(msg)});
            }
        }
        if (!symmetric) {
            for (std::size_t i = 0; i < n; ++i)
                for (std::size_t j = i + 1; j < n; ++j)
                    for (std::size_t a = i; a < n; ++a)
                        for (std::size_t b = (a == i ? j + 1 : a + 1); b < n; ++b) {
                            const double diff = std::abs(d[i][j] - d[a][b]);
                            if (diff < 2.0 * margin)
                                v.warnings.push_back(
                                    {IssueKind::CLOSE_DISTANCES, tool.name, "",
                                     "tool " + name + ": d(" + std::to_string(i) + "," + std::to_string(j) +
                                         ") = " + twoDecimals(d[i][j]) + " mm and d(" + std::to_string(a) + "," +
                                         std::to_string(b) + ") = " + twoDecimals(d[a][b]) + " mm differ by only " + twoDecimals(diff) +
                                         " mm, less than twice the separability margin " + twoDecimals(margin) + " mm"});
                        }
        }
    }

    // Across tools: k_B markers of A taken for tool B.
    for (std::size_t ta = 0; ta < tools.size(); ++ta) {
        for (std::size_t tb = 0; tb < tools.size(); ++tb) {
            if (ta == tb || !usable[ta] || !usable[tb]) continue;
            const std::size_t kb = identificationCount(tools[tb].markers.size(), options.allow_partial);
            if (tools[ta].markers.size() < kb) continue;
            RelabelSearch cross(dist[ta], dist[tb], kb, margin, false);
            if (auto r = cross.run()) {
                refuse(IssueKind::CROSS_TOOL, tools[ta].name, tools[tb].name,
                       "markers " + tuple(r->from) + " of tool " + quoted(tools[ta].name) + " match markers " +
                           tuple(r->to) + " of tool " + quoted(tools[tb].name) + " within the separability margin " +
                           twoDecimals(margin) + " mm (" + describePairs(*r, dist[ta], dist[tb], false) +
                           "): " + quoted(tools[ta].name) + " could be identified as " + quoted(tools[tb].name));
            } else if (cross.exhausted()) {
                refuse(IssueKind::CROSS_TOOL, tools[ta].name, tools[tb].name,
                       "the check of tool " + quoted(tools[ta].name) + " against " + quoted(tools[tb].name) +
                           " exceeded its search bound");
            }
        }
    }

    v.refused_tools.assign(refused.begin(), refused.end());
    v.refused_tools.erase(std::remove(v.refused_tools.begin(), v.refused_tools.end(), std::string()),
                          v.refused_tools.end());
    v.ok = v.reasons.empty();
    return v;
}

}  // namespace trident::tool_identification
