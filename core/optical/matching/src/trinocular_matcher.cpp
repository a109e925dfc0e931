#include "trident/matching/trinocular_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "trident/camera/epipolar.hpp"

namespace trident::matching {
namespace {

using camera::CameraRig;
using triangulation::Observation;

struct Views {
    const CameraRig& rig;
    std::vector<std::vector<Eigen::Vector2d>> ideal;  // undistorted detections per camera
    std::vector<std::vector<Eigen::Matrix3d>> F;      // F[a][b]: x_b^T F x_a = 0

    Views(const CameraRig& r, const std::vector<std::vector<Eigen::Vector2d>>& det) : rig(r) {
        const std::size_t n = rig.cameras.size();
        ideal.resize(n);
        for (std::size_t c = 0; c < n; ++c) {
            for (const auto& p : det[c]) ideal[c].push_back(rig.cameras[c].undistortPixel(p));
        }
        F.assign(n, std::vector<Eigen::Matrix3d>(n, Eigen::Matrix3d::Zero()));
        for (std::size_t a = 0; a < n; ++a) {
            for (std::size_t b = 0; b < n; ++b) {
                if (a != b) F[a][b] = camera::fundamental(rig.cameras[a], rig.cameras[b]);
            }
        }
    }
    double epipolarDistance(std::size_t a, int i, std::size_t b, int j) const {
        return camera::pointLineDistance(camera::epipolarLine(F[a][b], ideal[a][static_cast<std::size_t>(i)]),
                                         ideal[b][static_cast<std::size_t>(j)]);
    }
};

triangulation::TriangulationOptions options(const MatchSettings& s) {
    triangulation::TriangulationOptions o;
    o.sigma_px = s.sigma_px;
    return o;
}

MatchedPoint makePoint(const CameraRig& rig, const std::vector<std::vector<Eigen::Vector2d>>& det,
                       const std::vector<int>& indices, const MatchSettings& s) {
    MatchedPoint m;
    m.detection = indices;
    std::vector<Observation> obs;
    for (std::size_t c = 0; c < indices.size(); ++c) {
        if (indices[c] >= 0) obs.push_back({c, det[c][static_cast<std::size_t>(indices[c])]});
    }
    m.point = triangulation::triangulate(rig.cameras, obs, options(s));
    return m;
}

// The index order left, middle, right when the rig has those names, else file order.
std::vector<std::size_t> trinocularOrder(const CameraRig& rig) {
    const auto l = rig.indexOf(camera::kLeft), m = rig.indexOf(camera::kMiddle), r = rig.indexOf(camera::kRight);
    if (l && m && r) return {*l, *m, *r};
    return {0, 1, 2};
}

struct Triple {
    int i, j, k;
    double cost;
};

// Predicted ideal pixel in view c of the pair (a:i, b:j): eq. 8's line intersection when the lines
// cross clearly, else transfer through the triangulated pair.
std::optional<Eigen::Vector2d> predictThird(const Views& v, const std::vector<std::vector<Eigen::Vector2d>>& det,
                                            std::size_t a, int i, std::size_t b, int j, std::size_t c,
                                            const MatchSettings& s) {
    const Eigen::Vector3d l1 = camera::epipolarLine(v.F[a][c], v.ideal[a][static_cast<std::size_t>(i)]);
    const Eigen::Vector3d l2 = camera::epipolarLine(v.F[b][c], v.ideal[b][static_cast<std::size_t>(j)]);
    if (camera::lineAngle(l1, l2) > s.min_line_angle_deg * std::numbers::pi / 180.0) {
        return camera::intersectLines(l1, l2);
    }
    const auto t = triangulation::triangulate(
        v.rig.cameras, {{a, det[a][static_cast<std::size_t>(i)]}, {b, det[b][static_cast<std::size_t>(j)]}}, options(s));
    if (!t.ok() || !v.rig.cameras[c].isInFront(t.point, 1.0)) return std::nullopt;
    return v.rig.cameras[c].projectIdeal(t.point);
}

// Pairs (i in a, j in b) among unused detections: unique ones become points, the rest groups.
void matchPairs(const Views& v, const std::vector<std::vector<Eigen::Vector2d>>& det, std::size_t a, std::size_t b,
                std::vector<std::vector<bool>>& used, const MatchSettings& s, MatchResult& out) {
    std::vector<std::pair<int, int>> pairs;
    for (int i = 0; i < static_cast<int>(v.ideal[a].size()); ++i) {
        if (used[a][static_cast<std::size_t>(i)]) continue;
        for (int j = 0; j < static_cast<int>(v.ideal[b].size()); ++j) {
            if (used[b][static_cast<std::size_t>(j)] || v.epipolarDistance(a, i, b, j) > s.epipolar_tolerance_px)
                continue;
            if (pairs.size() >= s.max_candidates) {
                out.truncated = true;
                break;
            }
            pairs.emplace_back(i, j);
        }
    }
    // Connected components of the candidate graph: a single edge is a unique match.
    std::vector<int> component(pairs.size(), -1);
    int components = 0;
    for (std::size_t p = 0; p < pairs.size(); ++p) {
        if (component[p] >= 0) continue;
        std::vector<std::size_t> stack{p};
        component[p] = components;
        while (!stack.empty()) {
            const auto q = stack.back();
            stack.pop_back();
            for (std::size_t r = 0; r < pairs.size(); ++r) {
                if (component[r] < 0 && (pairs[r].first == pairs[q].first || pairs[r].second == pairs[q].second)) {
                    component[r] = components;
                    stack.push_back(r);
                }
            }
        }
        ++components;
    }
    const int group_base = out.ambiguous_groups;
    std::vector<int> size(static_cast<std::size_t>(components), 0);
    for (int c : component) ++size[static_cast<std::size_t>(c)];
    std::vector<int> group_of(static_cast<std::size_t>(components), -1);
    for (std::size_t p = 0; p < pairs.size(); ++p) {
        std::vector<int> idx(v.rig.cameras.size(), -1);
        idx[a] = pairs[p].first;
        idx[b] = pairs[p].second;
        MatchedPoint m = makePoint(v.rig, det, idx, s);
        if (!m.point.ok() || m.point.rms_px > s.max_pair_rms_px) continue;
        const auto comp = static_cast<std::size_t>(component[p]);
        if (size[comp] > 1) {
            if (group_of[comp] < 0) group_of[comp] = group_base + static_cast<int>(comp);
            m.group = group_of[comp];
        }
        out.points.push_back(std::move(m));
        used[a][static_cast<std::size_t>(pairs[p].first)] = true;
        used[b][static_cast<std::size_t>(pairs[p].second)] = true;
    }
    for (std::size_t c = 0; c < group_of.size(); ++c) {
        if (group_of[c] >= 0) ++out.ambiguous_groups;
    }
    // Keep group ids dense.
    int next = group_base;
    std::vector<std::pair<int, int>> remap;
    for (auto& m : out.points) {
        if (m.group < group_base) continue;
        auto it = std::find_if(remap.begin(), remap.end(), [&](const auto& r) { return r.first == m.group; });
        if (it == remap.end()) {
            remap.emplace_back(m.group, next++);
            it = remap.end() - 1;
        }
        m.group = it->second;
    }
}

void countBinocular(MatchResult& out) {
    out.binocular = 0;
    for (const auto& p : out.points) {
        if (p.views() == 2 && p.group < 0) ++out.binocular;
    }
}

}  // namespace

int MatchedPoint::views() const {
    return static_cast<int>(std::count_if(detection.begin(), detection.end(), [](int d) { return d >= 0; }));
}

MatchResult matchAndTriangulate(const CameraRig& rig, const std::vector<std::vector<Eigen::Vector2d>>& detections,
                                const std::vector<bool>& active, const MatchSettings& s) {
    MatchResult out;
    const std::size_t n = rig.cameras.size();
    if (detections.size() != n || active.size() != n) throw Error("matching: one detection list per rig camera needed");
    std::vector<std::vector<Eigen::Vector2d>> det(n);
    for (std::size_t c = 0; c < n; ++c) {
        if (active[c]) det[c] = detections[c];
    }
    const Views v(rig, det);
    std::vector<std::vector<bool>> used(n);
    for (std::size_t c = 0; c < n; ++c) used[c].assign(det[c].size(), false);

    if (n == 3 && active[0] && active[1] && active[2]) {
        const auto order = trinocularOrder(rig);
        const std::size_t L = order[0], M = order[1], R = order[2];
        std::vector<Triple> triples;
        for (int i = 0; i < static_cast<int>(det[L].size()); ++i) {
            for (int j = 0; j < static_cast<int>(det[M].size()); ++j) {
                const double d_lm = v.epipolarDistance(L, i, M, j);  // eq. 7
                if (d_lm > s.epipolar_tolerance_px) continue;
                const auto predicted = predictThird(v, det, L, i, M, j, R, s);  // eq. 8
                if (!predicted) continue;
                for (int k = 0; k < static_cast<int>(det[R].size()); ++k) {
                    const double d_t = (v.ideal[R][static_cast<std::size_t>(k)] - *predicted).norm();
                    if (d_t > s.transfer_tolerance_px) continue;
                    const double d_lr = v.epipolarDistance(L, i, R, k);
                    const double d_mr = v.epipolarDistance(M, j, R, k);  // verification back in the middle view
                    if (d_lr > s.epipolar_tolerance_px || d_mr > s.epipolar_tolerance_px) continue;
                    triples.push_back({i, j, k, d_lm * d_lm + d_lr * d_lr + d_mr * d_mr + d_t * d_t});
                }
            }
        }
        std::sort(triples.begin(), triples.end(), [](const Triple& x, const Triple& y) { return x.cost < y.cost; });
        for (const auto& t : triples) {
            if (used[L][static_cast<std::size_t>(t.i)] || used[M][static_cast<std::size_t>(t.j)] ||
                used[R][static_cast<std::size_t>(t.k)])
                continue;
            std::vector<int> idx(n, -1);
            idx[L] = t.i;
            idx[M] = t.j;
            idx[R] = t.k;
            MatchedPoint m = makePoint(rig, det, idx, s);
            if (!m.point.ok()) continue;
            used[L][static_cast<std::size_t>(t.i)] = used[M][static_cast<std::size_t>(t.j)] =
                used[R][static_cast<std::size_t>(t.k)] = true;
            // A view far off the common point (a blob merged with another LED, a reflection on the
            // LED) is dropped; the other two views give the point.
            std::size_t worst = 0;
            for (std::size_t r = 1; r < m.point.residuals.size(); ++r) {
                if (m.point.residuals[r].residual_px.norm() > m.point.residuals[worst].residual_px.norm()) worst = r;
            }
            if (m.point.residuals[worst].residual_px.norm() > s.max_view_residual_px) {
                idx[m.point.residuals[worst].camera] = -1;
                MatchedPoint pair = makePoint(rig, det, idx, s);
                if (!pair.point.ok() || pair.point.rms_px > s.max_pair_rms_px) continue;
                out.points.push_back(std::move(pair));
                ++out.dropped_views;
                continue;
            }
            out.points.push_back(std::move(m));
            ++out.trinocular;
        }
    }
    if (s.binocular) {
        for (std::size_t a = 0; a < n; ++a) {
            for (std::size_t b = a + 1; b < n; ++b) {
                if (active[a] && active[b]) matchPairs(v, det, a, b, used, s, out);
            }
        }
    }
    countBinocular(out);
    return out;
}

int dropSharedBlobViews(const CameraRig& rig, const std::vector<std::vector<Eigen::Vector2d>>& detections,
                        const std::vector<std::vector<double>>& blob_radius, MatchResult& result,
                        const MatchSettings& s) {
    const std::size_t n = rig.cameras.size();
    if (detections.size() != n || blob_radius.size() != n) throw Error("matching: one detection list per rig camera needed");
    for (std::size_t c = 0; c < n; ++c) {
        if (blob_radius[c].size() != detections[c].size()) throw Error("matching: one blob radius per detection needed");
    }
    struct Projected {
        std::size_t point;
        int detection;  // the point's own detection in that camera, -1 if none
        Eigen::Vector2d pixel;
    };
    std::vector<std::vector<Projected>> unique(n);  // per camera: the unique points' projections, once
    for (std::size_t i = 0; i < result.points.size(); ++i) {
        const auto& q = result.points[i];
        if (q.group >= 0) continue;
        for (std::size_t c = 0; c < n; ++c) {
            if (rig.cameras[c].isInFront(q.point.point, 1.0))
                unique[c].push_back({i, q.detection[c], rig.cameras[c].project(q.point.point)});
        }
    }
    std::vector<std::vector<int>> keep;  // per point: its detections after the drop
    int dropped = 0;
    for (std::size_t i = 0; i < result.points.size(); ++i) {
        const auto& p = result.points[i];
        std::vector<int> idx = p.detection;
        for (std::size_t c = 0; c < n; ++c) {
            const int d = p.detection[c];
            if (d < 0) continue;
            const Eigen::Vector2d& centre = detections[c][static_cast<std::size_t>(d)];
            const double radius = blob_radius[c][static_cast<std::size_t>(d)];
            const bool shared = std::any_of(unique[c].begin(), unique[c].end(), [&](const Projected& q) {
                return q.point != i && q.detection != d && (q.pixel - centre).norm() < radius;
            });
            if (shared) idx[c] = -1;
        }
        dropped += p.views() - static_cast<int>(std::count_if(idx.begin(), idx.end(), [](int d) { return d >= 0; }));
        keep.push_back(std::move(idx));
    }
    if (dropped == 0) return 0;
    std::vector<MatchedPoint> points;
    for (std::size_t i = 0; i < result.points.size(); ++i) {
        MatchedPoint& p = result.points[i];
        if (keep[i] == p.detection) {
            points.push_back(std::move(p));
            continue;
        }
        if (p.views() == 3 && p.group < 0) --result.trinocular;
        if (std::count_if(keep[i].begin(), keep[i].end(), [](int d) { return d >= 0; }) < 2) continue;
        MatchedPoint q = makePoint(rig, detections, keep[i], s);
        q.group = p.group;
        if (q.point.ok() && q.point.rms_px <= s.max_pair_rms_px) points.push_back(std::move(q));
    }
    result.points = std::move(points);
    result.shared_blob_views += dropped;
    countBinocular(result);
    return dropped;
}

MatchResult matchPairNearest(const CameraRig& rig, const std::vector<std::vector<Eigen::Vector2d>>& detections,
                             std::size_t a, std::size_t b, const MatchSettings& s) {
    MatchResult out;
    const std::size_t n = rig.cameras.size();
    std::vector<std::vector<Eigen::Vector2d>> det(n);
    det[a] = detections[a];
    det[b] = detections[b];
    const Views v(rig, det);
    std::vector<bool> used_b(det[b].size(), false);
    for (int i = 0; i < static_cast<int>(det[a].size()); ++i) {
        int best = -1;
        double best_d = s.epipolar_tolerance_px;
        for (int j = 0; j < static_cast<int>(det[b].size()); ++j) {
            const double d = v.epipolarDistance(a, i, b, j);
            if (!used_b[static_cast<std::size_t>(j)] && d <= best_d) {
                best = j;
                best_d = d;
            }
        }
        if (best < 0) continue;
        std::vector<int> idx(n, -1);
        idx[a] = i;
        idx[b] = best;
        MatchedPoint m = makePoint(rig, det, idx, s);
        if (!m.point.ok()) continue;
        used_b[static_cast<std::size_t>(best)] = true;
        out.points.push_back(std::move(m));
    }
    countBinocular(out);
    return out;
}

}  // namespace trident::matching
