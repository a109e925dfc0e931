#include "trident/tool_identification/identification.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <tuple>
#include <utility>

namespace trident::tool_identification {

namespace {

struct Pt {
    Eigen::Vector3d p;
    Eigen::Matrix3d cov;
    int group = -1;
    int index = -1;
    const std::vector<std::string>* cameras = nullptr;
    const std::vector<int>* keys = nullptr;
};

// Two different points that cannot both be real: same hypothesis group or a shared exclusive key.
bool excludes(const Pt& a, const Pt& b) {
    if (a.group >= 0 && a.group == b.group) return true;
    if (!a.keys || !b.keys) return false;
    for (int k : *a.keys) {
        if (std::find(b.keys->begin(), b.keys->end(), k) != b.keys->end()) return true;
    }
    return false;
}

struct Candidate {
    std::vector<int> assign;  // per marker: internal point id, -1 hidden
    int used = 0;
    RigidFit fit;
    double noise_fre = 0.0;  // FRE quantile from noise alone
    int probed_marker = -1;  // >= 0: completed by the hidden-marker probe (this marker's point)
    double probe_distance = 0.0;
};

struct SearchOutcome {
    std::vector<Candidate> candidates;
    bool truncated = false;
    std::string truncation_reason;
};

std::string fmt(double v, int decimals = 3) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

bool finitePoint(const MeasuredPoint& m) {
    if (!m.position.allFinite() || !m.covariance.allFinite()) return false;
    for (int i = 0; i < 3; ++i)
        if (m.covariance(i, i) < 0.0) return false;
    return true;
}

std::size_t allowedHidden(const ToolDefinition& tool, const IdentificationOptions& o) {
    return (o.allow_partial && tool.markers.size() >= 4) ? 1 : 0;
}

RigidFit fitAssignment(const ToolDefinition& tool, const std::vector<Pt>& pts, const std::vector<int>& assign,
                       const IdentificationOptions& o, double* noise_fre) {
    std::vector<Eigen::Vector3d> model, measured;
    std::vector<Eigen::Matrix3d> covs;
    bool positive = true;
    for (std::size_t i = 0; i < assign.size(); ++i) {
        if (assign[i] < 0) continue;
        const Pt& p = pts[static_cast<std::size_t>(assign[i])];
        model.push_back(tool.markers[i]);
        measured.push_back(p.p);
        covs.push_back(p.cov);
        positive = positive && p.cov.trace() > 0.0;
    }
    if (noise_fre) *noise_fre = noiseFreQuantile(covs, o.ambiguity_noise_z);
    // Exact (zero-covariance) points: unit weights, no pose covariance.
    if (!positive) return fitRigid(model, measured, {}, Weighting::UNIT);
    return fitRigid(model, measured, covs, o.weighting);
}

class Search {
public:
    Search(const ToolDefinition& tool, const std::vector<Pt>& pts, const IdentificationOptions& o)
        : tool_(tool),
          pts_(pts),
          o_(o),
          n_(tool.markers.size()),
          assign_(n_, -1),
          hidden_allowed_(allowedHidden(tool, o)) {
        dmodel_.assign(n_, std::vector<double>(n_, 0.0));
        for (std::size_t i = 0; i < n_; ++i)
            for (std::size_t j = 0; j < n_; ++j) dmodel_[i][j] = (tool.markers[i] - tool.markers[j]).norm();
        min_tol_ = std::max(o.min_tolerance_mm, 0.0);
        max_tol_ = std::max(o.max_tolerance_mm, min_tol_);
    }

    SearchOutcome run() {
        recurse(0, 0);
        if (!out_.truncated && hidden_allowed_ > 0 && o_.hidden_marker_probe_mm > 0.0) extendByProbe();
        return std::move(out_);
    }

private:
    double tolerance(const Pt& a, const Pt& b, const Eigen::Vector3d& u) const {
        const double var = u.dot((a.cov + b.cov) * u);
        const double tol = o_.tolerance_sigmas * std::sqrt(std::max(var, 0.0));
        return std::clamp(tol, min_tol_, max_tol_);
    }

    void truncate(std::string why) {
        if (!out_.truncated) {
            out_.truncated = true;
            out_.truncation_reason = std::move(why);
        }
    }

    void recurse(std::size_t i, std::size_t hidden) {
        if (out_.truncated) return;
        if (i == n_) {
            addCandidate(hidden);
            return;
        }
        int anchor = -1;
        for (std::size_t a = 0; a < i && anchor < 0; ++a)
            if (assign_[a] >= 0) anchor = static_cast<int>(a);

        for (std::size_t q = 0; q < pts_.size(); ++q) {
            if (++steps_ > o_.max_search_steps) {
                truncate("search bound of " + std::to_string(o_.max_search_steps) + " point tests reached among " +
                         std::to_string(pts_.size()) + " points");
                return;
            }
            const Pt& pq = pts_[q];
            if (anchor >= 0) {
                const Pt& pa = pts_[static_cast<std::size_t>(assign_[static_cast<std::size_t>(anchor)])];
                const double d = (pq.p - pa.p).norm();
                if (std::abs(d - dmodel_[static_cast<std::size_t>(anchor)][i]) > max_tol_) continue;
            }
            bool ok = true;
            for (std::size_t b = 0; b < i && ok; ++b) {
                if (assign_[b] < 0) continue;
                const Pt& pb = pts_[static_cast<std::size_t>(assign_[b])];
                if (assign_[b] == static_cast<int>(q) || excludes(pq, pb)) {
                    ok = false;
                    break;
                }
                const Eigen::Vector3d diff = pq.p - pb.p;
                const double d = diff.norm();
                const Eigen::Vector3d u = d > 0.0 ? Eigen::Vector3d(diff / d) : Eigen::Vector3d::Zero();
                ok = std::abs(d - dmodel_[b][i]) <= tolerance(pb, pq, u);
            }
            if (!ok) continue;
            assign_[i] = static_cast<int>(q);
            recurse(i + 1, hidden);
            assign_[i] = -1;
            if (out_.truncated) return;
        }
        if (hidden < hidden_allowed_) recurse(i + 1, hidden + 1);
    }

    void addCandidate(std::size_t hidden) {
        Candidate c;
        c.assign = assign_;
        c.used = static_cast<int>(n_ - hidden);
        if (c.used < 3) return;
        c.fit = fitAssignment(tool_, pts_, c.assign, o_, &c.noise_fre);
        if (!c.fit.valid) return;
        if (out_.candidates.size() >= o_.max_candidates) {
            truncate("more than " + std::to_string(o_.max_candidates) + " assignments fit the distances among " +
                     std::to_string(pts_.size()) + " points");
            return;
        }
        out_.candidates.push_back(std::move(c));
    }

    // A marker that the distance test left out may still be seen, displaced (bent template, knocked
    // marker) or just beyond the tolerance: for every assignment with a hidden marker, the nearest
    // point within hidden_marker_probe_mm of where the fit puts that marker completes it into an
    // all-marker assignment, judged by its FRE like any other.
    void extendByProbe() {
        std::set<std::vector<int>> full;
        for (const auto& c : out_.candidates)
            if (c.used == static_cast<int>(n_)) full.insert(c.assign);
        const std::size_t partial_count = out_.candidates.size();
        for (std::size_t k = 0; k < partial_count && !out_.truncated; ++k) {
            const Candidate& c = out_.candidates[k];
            if (c.used == static_cast<int>(n_)) continue;
            std::size_t hidden = 0;
            while (hidden < n_ && c.assign[hidden] >= 0) ++hidden;
            const Eigen::Vector3d x = c.fit.transform * tool_.markers[hidden];
            int found = -1;
            double best = o_.hidden_marker_probe_mm;
            for (std::size_t q = 0; q < pts_.size(); ++q) {
                const Pt& pq = pts_[q];
                bool ok = true;
                for (int a : c.assign)
                    if (a >= 0 && (a == static_cast<int>(q) || excludes(pq, pts_[static_cast<std::size_t>(a)])))
                        ok = false;
                if (!ok) continue;
                const double d = (pq.p - x).norm();
                if (d <= best) {
                    best = d;
                    found = static_cast<int>(q);
                }
            }
            if (found < 0) continue;
            std::vector<int> assign = c.assign;
            assign[hidden] = found;
            if (!full.insert(assign).second) continue;
            Candidate e;
            e.assign = std::move(assign);
            e.used = static_cast<int>(n_);
            e.fit = fitAssignment(tool_, pts_, e.assign, o_, &e.noise_fre);
            if (!e.fit.valid) continue;
            e.probed_marker = static_cast<int>(hidden);
            e.probe_distance = best;
            if (out_.candidates.size() >= o_.max_candidates) {
                truncate("more than " + std::to_string(o_.max_candidates) + " assignments fit the distances among " +
                         std::to_string(pts_.size()) + " points");
                return;
            }
            out_.candidates.push_back(std::move(e));
        }
    }

    const ToolDefinition& tool_;
    const std::vector<Pt>& pts_;
    const IdentificationOptions& o_;
    std::size_t n_;
    std::vector<int> assign_;
    std::size_t hidden_allowed_;
    std::vector<std::vector<double>> dmodel_;
    double min_tol_ = 0.0;
    double max_tol_ = 0.0;
    std::size_t steps_ = 0;
    SearchOutcome out_;
};

struct Claims {
    std::set<int> points;  // internal ids
    std::set<int> groups;
    std::set<int> keys;

    bool frees(const Candidate& c, const std::vector<Pt>& pts) const {
        for (int a : c.assign) {
            if (a < 0) continue;
            if (points.count(a)) return false;
            const Pt& p = pts[static_cast<std::size_t>(a)];
            if (p.group >= 0 && groups.count(p.group)) return false;
            if (p.keys) {
                for (int k : *p.keys) {
                    if (keys.count(k)) return false;
                }
            }
        }
        return true;
    }
    void claim(const std::vector<int>& assign, const std::vector<Pt>& pts) {
        for (int a : assign) {
            if (a < 0) continue;
            points.insert(a);
            const Pt& p = pts[static_cast<std::size_t>(a)];
            if (p.group >= 0) groups.insert(p.group);
            if (p.keys) keys.insert(p.keys->begin(), p.keys->end());
        }
    }
};

std::string pointList(const std::vector<int>& assign, const std::vector<Pt>& pts) {
    std::string s = "(";
    for (std::size_t i = 0; i < assign.size(); ++i) {
        if (i) s += ", ";
        s += assign[i] < 0 ? std::string("-") : std::to_string(pts[static_cast<std::size_t>(assign[i])].index);
    }
    return s + ")";
}

std::vector<std::string> cameraUnion(const std::vector<std::vector<int>>& assigns, const std::vector<Pt>& pts) {
    std::set<std::string> cams;
    for (const auto& assign : assigns)
        for (int a : assign)
            if (a >= 0 && pts[static_cast<std::size_t>(a)].cameras)
                for (const auto& c : *pts[static_cast<std::size_t>(a)].cameras) cams.insert(c);
    return {cams.begin(), cams.end()};
}

// Fills pose, FRE, per-marker matches and cameras from an assignment and its fit.
void fillPosed(ToolResult& r, const ToolDefinition& tool, const std::vector<Pt>& pts, const std::vector<int>& assign,
               const RigidFit& fit) {
    r.pose = RigidTransform(tool.name, frames::kTracker, fit.transform);
    r.fit = fit;
    r.fre_mm = fit.fre_mm;
    r.markers_used = 0;
    std::size_t k = 0;
    for (std::size_t i = 0; i < tool.markers.size(); ++i) {
        MarkerMatch& m = r.markers[i];
        m.fitted = fit.transform * tool.markers[i];
        if (assign[i] >= 0) {
            m.point_index = pts[static_cast<std::size_t>(assign[i])].index;
            m.residual = fit.residuals[k];
            m.residual_mm = fit.residuals_mm[k];
            ++k;
            ++r.markers_used;
        }
    }
    r.cameras_used = cameraUnion({assign}, pts);
}

std::string worstResidual(const ToolResult& r) {
    std::size_t worst = 0;
    for (std::size_t i = 0; i < r.markers.size(); ++i)
        if (r.markers[i].residual_mm > r.markers[worst].residual_mm) worst = i;
    return "largest residual " + fmt(r.markers.empty() ? 0.0 : r.markers[worst].residual_mm) + " mm at marker " +
           std::to_string(worst);
}

struct ToolState {
    SearchOutcome search;
    bool resolved = false;
};

ToolResult decide(const ToolDefinition& tool, const std::vector<Pt>& pts, const ToolState& state,
                  const std::vector<const Candidate*>& available, const IdentificationOptions& o, Claims& claims) {
    ToolResult r;
    r.name = tool.name;
    r.markers.resize(tool.markers.size());
    r.candidates = state.search.candidates.size();
    r.search_truncated = state.search.truncated;
    const std::size_t n = tool.markers.size();
    const std::string limit = " (limit " + fmt(tool.max_fre_mm) + " mm)";

    if (available.empty()) {
        r.status = ToolStatus::MISSING;
        if (state.search.truncated)
            r.message = "not identified: " + state.search.truncation_reason;
        else if (!state.search.candidates.empty())
            r.message = "every assignment within tolerance uses points claimed by other tools or hypothesis groups";
        else
            r.message = "no assignment of the " + std::to_string(n) + " markers within tolerance among " +
                        std::to_string(pts.size()) + " points" +
                        (allowedHidden(tool, o) ? " (one marker may be hidden)"
                         : tool.markers.size() >= 4 && pts.size() > o.max_points_partial
                             ? " (all markers must be seen among this many points)"
                             : " (all markers must be seen)");
        return r;
    }

    std::vector<const Candidate*> pool;
    for (const auto* c : available)
        if (c->used == static_cast<int>(n)) pool.push_back(c);
    if (pool.empty()) pool = available;
    std::stable_sort(pool.begin(), pool.end(),
                     [](const Candidate* a, const Candidate* b) { return a->fit.fre_mm < b->fit.fre_mm; });
    const Candidate& best = *pool.front();

    if (state.search.truncated) {
        r.status = ToolStatus::AMBIGUOUS;
        r.fre_mm = best.fit.fre_mm;
        r.cameras_used = cameraUnion({best.assign}, pts);
        r.message = "not reported: " + state.search.truncation_reason + "; the best assignment so far, points " +
                    pointList(best.assign, pts) + " with FRE " + fmt(best.fit.fre_mm) +
                    " mm, could not be checked against the others";
        claims.claim(best.assign, pts);
        return r;
    }

    const std::string probed =
        best.probed_marker >= 0
            ? "marker " + std::to_string(best.probed_marker) + " seen " + fmt(best.probe_distance) +
                  " mm from where the other markers put it (point " +
                  std::to_string(
                      pts[static_cast<std::size_t>(best.assign[static_cast<std::size_t>(best.probed_marker)])].index) +
                  ")"
            : std::string();
    if (best.fit.fre_mm > tool.max_fre_mm) {
        r.status = ToolStatus::BAD_FIT;
        fillPosed(r, tool, pts, best.assign, best.fit);
        r.message = "FRE " + fmt(best.fit.fre_mm) + " mm over the limit " + fmt(tool.max_fre_mm) + " mm with " +
                    std::to_string(r.markers_used) + " of " + std::to_string(n) + " markers, " + worstResidual(r) +
                    (probed.empty() ? "" : "; " + probed + ": template deformed, marker displaced, or a reflection");
        claims.claim(best.assign, pts);
        return r;
    }

    const double threshold = o.ambiguity_ratio * std::max(best.fit.fre_mm, best.noise_fre);
    std::vector<const Candidate*> rivals;
    for (std::size_t j = 1; j < pool.size(); ++j)
        if (pool[j]->fit.fre_mm <= tool.max_fre_mm && pool[j]->fit.fre_mm <= threshold) rivals.push_back(pool[j]);
    if (!rivals.empty()) {
        r.status = ToolStatus::AMBIGUOUS;
        r.fre_mm = best.fit.fre_mm;
        std::vector<std::vector<int>> all{best.assign};
        for (const auto* c : rivals) all.push_back(c->assign);
        r.cameras_used = cameraUnion(all, pts);
        r.message = std::to_string(rivals.size() + 1) + " assignments fit comparably (FRE within x" +
                    fmt(o.ambiguity_ratio, 2) + "): points " + pointList(best.assign, pts) + " FRE " +
                    fmt(best.fit.fre_mm) + " mm and points " + pointList(rivals.front()->assign, pts) + " FRE " +
                    fmt(rivals.front()->fit.fre_mm) + " mm; no pose reported";
        for (const auto& a : all) claims.claim(a, pts);
        return r;
    }

    if (best.used == static_cast<int>(n)) {
        r.status = ToolStatus::OK;
        fillPosed(r, tool, pts, best.assign, best.fit);
        r.message = std::to_string(n) + " of " + std::to_string(n) + " markers, FRE " + fmt(best.fit.fre_mm) + " mm" +
                    limit + (probed.empty() ? "" : "; " + probed);
        claims.claim(best.assign, pts);
        return r;
    }

    std::size_t hidden = 0;
    while (hidden < n && best.assign[hidden] >= 0) ++hidden;
    r.status = ToolStatus::PARTIALLY_VISIBLE;
    fillPosed(r, tool, pts, best.assign, best.fit);
    r.message = std::to_string(n - 1) + " of " + std::to_string(n) + " markers (marker " + std::to_string(hidden) +
                " hidden), FRE " + fmt(best.fit.fre_mm) + " mm" + limit;
    claims.claim(best.assign, pts);
    return r;
}

bool usableDefinition(const ToolDefinition& t) {
    if (t.markers.size() < 3) return false;
    for (const auto& m : t.markers)
        if (!m.allFinite()) return false;
    return true;
}

}  // namespace

std::vector<int> ToolResult::pointIndices() const {
    std::vector<int> out;
    out.reserve(markers.size());
    for (const auto& m : markers) out.push_back(m.point_index);
    return out;
}

IdentificationResult identifyTools(const std::vector<ToolDefinition>& tools, const std::vector<MeasuredPoint>& points,
                                   const IdentificationOptions& options) {
    IdentificationResult result;
    result.tools.resize(tools.size());
    for (std::size_t t = 0; t < tools.size(); ++t) {
        result.tools[t].name = tools[t].name;
        result.tools[t].markers.resize(tools[t].markers.size());
    }

    std::vector<Pt> pts;
    pts.reserve(points.size());
    for (const auto& m : points) {
        if (!finitePoint(m)) {
            ++result.points_rejected;
            continue;
        }
        pts.push_back(
            {m.position, 0.5 * (m.covariance + m.covariance.transpose()), m.hypothesis_group, m.index, &m.cameras,
             &m.exclusive_keys});
    }
    if (result.points_rejected > 0)
        result.message =
            std::to_string(result.points_rejected) + " points with a non-finite position or covariance ignored";

    if (pts.size() > options.max_points) {
        const std::string why = std::to_string(pts.size()) + " points, more than the bound of " +
                                std::to_string(options.max_points) + ": identification not attempted";
        result.message += (result.message.empty() ? "" : "; ") + why;
        for (auto& r : result.tools) {
            r.status = ToolStatus::MISSING;
            r.search_truncated = true;
            r.message = "not identified: " + why;
        }
        for (const auto& p : pts) result.unused_points.push_back(p.index);
        return result;
    }

    IdentificationOptions search_options = options;
    if (options.allow_partial && pts.size() > options.max_points_partial) {
        search_options.allow_partial = false;
        result.message += std::string(result.message.empty() ? "" : "; ") + std::to_string(pts.size()) +
                          " points, more than " + std::to_string(options.max_points_partial) +
                          ": every marker of a tool must be seen";
    }
    std::vector<ToolState> states(tools.size());
    for (std::size_t t = 0; t < tools.size(); ++t) {
        if (!usableDefinition(tools[t])) {
            states[t].resolved = true;
            result.tools[t].status = ToolStatus::MISSING;
            result.tools[t].message = "invalid tool definition: a tool needs at least 3 finite markers";
            continue;
        }
        states[t].search = Search(tools[t], pts, search_options).run();
    }

    // Greedy over tools: fits under their limit first, then the most markers, then the lowest FRE / limit.
    Claims claims;
    for (;;) {
        int pick = -1;
        std::tuple<bool, int, double> pick_key{false, 0, 0.0};
        std::vector<const Candidate*> pick_available;
        bool any_open = false;
        for (std::size_t t = 0; t < tools.size(); ++t) {
            if (states[t].resolved) continue;
            any_open = true;
            std::vector<const Candidate*> available;
            for (const auto& c : states[t].search.candidates)
                if (claims.frees(c, pts)) available.push_back(&c);
            if (available.empty()) continue;
            std::tuple<bool, int, double> key{true, std::numeric_limits<int>::max(), 0.0};
            for (const auto* c : available) {
                const std::tuple<bool, int, double> k{c->fit.fre_mm > tools[t].max_fre_mm, -c->used,
                                                      c->fit.fre_mm / std::max(tools[t].max_fre_mm, 1e-12)};
                key = std::min(key, k);
            }
            if (pick < 0 || key < pick_key) {
                pick = static_cast<int>(t);
                pick_key = key;
                pick_available = std::move(available);
            }
        }
        if (!any_open) break;
        if (pick < 0) {
            // Nothing left for the open tools.
            for (std::size_t t = 0; t < tools.size(); ++t) {
                if (states[t].resolved) continue;
                result.tools[t] = decide(tools[t], pts, states[t], {}, search_options, claims);
                states[t].resolved = true;
            }
            break;
        }
        const auto tp = static_cast<std::size_t>(pick);
        result.tools[tp] = decide(tools[tp], pts, states[tp], pick_available, search_options, claims);
        states[tp].resolved = true;
    }

    for (std::size_t q = 0; q < pts.size(); ++q)
        if (!claims.points.count(static_cast<int>(q))) result.unused_points.push_back(pts[q].index);
    return result;
}

ToolPose toToolPose(const ToolResult& r) {
    ToolPose p;
    p.name = r.name;
    p.status = r.status;
    p.pose = r.pose;
    if (r.pose) p.fre_mm = r.fre_mm;
    p.cameras_used = r.cameras_used;
    p.markers_used = r.markers_used;
    return p;
}

std::optional<FramedPoint> tipPosition(const ToolDefinition& tool, const RigidTransform& pose) {
    if (!tool.tip) return std::nullopt;
    return pose * FramedPoint{pose.from(), *tool.tip};
}

std::optional<Eigen::Vector3d> axisDirection(const ToolDefinition& tool, const RigidTransform& pose) {
    if (!tool.axis || !(tool.axis->norm() > 0.0)) return std::nullopt;
    return pose.applyToVector(tool.axis->normalized());
}

std::optional<Eigen::Matrix3d> tipCovariance(const ToolDefinition& tool, const ToolResult& result) {
    if (!tool.tip || !result.pose || !result.fit.valid || !result.fit.has_covariance) return std::nullopt;
    return predictedPointCovariance(result.fit, *tool.tip);
}

std::optional<Eigen::Matrix3d> axisCovariance(const ToolDefinition& tool, const ToolResult& result) {
    if (!tool.axis || !result.pose || !result.fit.valid || !result.fit.has_covariance) return std::nullopt;
    return predictedDirectionCovariance(result.fit, *tool.axis);
}

}  // namespace trident::tool_identification
