// Rigid-invariant pairing of two point sets by triplet hypotheses (see paired.hpp).
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <limits>
#include <map>
#include <tuple>

#include "trident/registration/paired.hpp"

namespace trident::registration {
namespace {

using Triplet = std::array<int, 3>;

Eigen::Isometry3d fitPairs(const std::vector<Eigen::Vector3d>& fixed, const std::vector<Eigen::Vector3d>& moving,
                           const std::vector<int>& moving_index) {
    std::vector<int> rows;
    for (std::size_t i = 0; i < moving_index.size(); ++i) {
        if (moving_index[i] >= 0) rows.push_back(static_cast<int>(i));
    }
    Eigen::Matrix3Xd f(3, static_cast<Eigen::Index>(rows.size())), m(3, static_cast<Eigen::Index>(rows.size()));
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const auto i = static_cast<std::size_t>(rows[r]);
        f.col(static_cast<Eigen::Index>(r)) = fixed[i];
        m.col(static_cast<Eigen::Index>(r)) = moving[static_cast<std::size_t>(moving_index[i])];
    }
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.matrix() = Eigen::umeyama(m, f, false);
    return t;
}

// Each fixed point takes its nearest unused transformed moving point within the gate, globally
// closest pairs first. Returns the assignment and the sum of squared distances.
std::pair<std::vector<int>, double> assign(const std::vector<Eigen::Vector3d>& fixed,
                                           const std::vector<Eigen::Vector3d>& moving, const Eigen::Isometry3d& t,
                                           double gate) {
    std::vector<std::tuple<double, int, int>> pairs;
    std::vector<Eigen::Vector3d> tm(moving.size());
    for (std::size_t j = 0; j < moving.size(); ++j) tm[j] = t * moving[j];
    for (std::size_t i = 0; i < fixed.size(); ++i) {
        for (std::size_t j = 0; j < moving.size(); ++j) {
            const double d = (tm[j] - fixed[i]).norm();
            if (d < gate) pairs.emplace_back(d, static_cast<int>(i), static_cast<int>(j));
        }
    }
    std::sort(pairs.begin(), pairs.end());
    std::vector<int> index(fixed.size(), -1);
    std::vector<bool> used(moving.size(), false);
    double sum2 = 0.0;
    for (const auto& [d, i, j] : pairs) {
        if (index[static_cast<std::size_t>(i)] >= 0 || used[static_cast<std::size_t>(j)]) continue;
        index[static_cast<std::size_t>(i)] = j;
        used[static_cast<std::size_t>(j)] = true;
        sum2 += d * d;
    }
    return {index, sum2};
}

double area(const std::vector<Eigen::Vector3d>& p, const Triplet& t) {
    return 0.5 * (p[static_cast<std::size_t>(t[1])] - p[static_cast<std::size_t>(t[0])])
                     .cross(p[static_cast<std::size_t>(t[2])] - p[static_cast<std::size_t>(t[0])])
                     .norm();
}

// A few large, mutually different fixed triplets (sharing at most one point), so that one outlier
// cannot spoil every hypothesis.
std::vector<Triplet> fixedTriplets(const std::vector<Eigen::Vector3d>& fixed) {
    const int n = static_cast<int>(fixed.size());
    std::vector<std::pair<double, Triplet>> all;
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j)
            for (int k = j + 1; k < n; ++k) all.push_back({area(fixed, {i, j, k}), Triplet{i, j, k}});
    std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<Triplet> chosen;
    const auto shared = [](const Triplet& a, const Triplet& b) {
        int s = 0;
        for (int x : a) s += static_cast<int>(std::count(b.begin(), b.end(), x));
        return s;
    };
    for (const auto& [a, t] : all) {
        if (chosen.size() >= 6 || a <= 0.0) break;
        if (std::all_of(chosen.begin(), chosen.end(), [&, &t = t](const Triplet& c) { return shared(c, t) <= 1; })) chosen.push_back(t);
    }
    for (const auto& [a, t] : all) {
        if (chosen.size() >= 6 || a <= 0.0) break;
        if (std::find(chosen.begin(), chosen.end(), t) == chosen.end()) chosen.push_back(t);
    }
    return chosen;
}

}  // namespace

Correspondence findCorrespondence(const std::vector<Eigen::Vector3d>& fixed,
                                  const std::vector<Eigen::Vector3d>& moving, double gate_mm, double ambiguity_mm) {
    Correspondence out;
    out.moving_index.assign(fixed.size(), -1);
    if (fixed.size() < 3 || moving.size() < 3) return out;
    const std::size_t nm = moving.size();
    Eigen::MatrixXd dm(static_cast<Eigen::Index>(nm), static_cast<Eigen::Index>(nm));
    for (std::size_t a = 0; a < nm; ++a)
        for (std::size_t b = 0; b < nm; ++b)
            dm(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) = (moving[a] - moving[b]).norm();
    const auto fd = [&](int i, int j) {
        return (fixed[static_cast<std::size_t>(i)] - fixed[static_cast<std::size_t>(j)]).norm();
    };

    struct Seen {
        double rms = 0.0;
        Eigen::Isometry3d t;
    };
    std::map<std::vector<int>, Seen> seen;  // every distinct assignment, with its RMS and transform
    for (const auto& [i, j, k] : fixedTriplets(fixed)) {
        const double dij = fd(i, j), djk = fd(j, k), dik = fd(i, k);
        for (int a = 0; a < static_cast<int>(nm); ++a) {
            for (int b = 0; b < static_cast<int>(nm); ++b) {
                if (b == a || std::abs(dm(a, b) - dij) >= gate_mm) continue;
                for (int c = 0; c < static_cast<int>(nm); ++c) {
                    if (c == a || c == b || std::abs(dm(b, c) - djk) >= gate_mm || std::abs(dm(a, c) - dik) >= gate_mm) continue;
                    std::vector<int> seed(fixed.size(), -1);
                    seed[static_cast<std::size_t>(i)] = a;
                    seed[static_cast<std::size_t>(j)] = b;
                    seed[static_cast<std::size_t>(k)] = c;
                    auto [index, sum2] = assign(fixed, moving, fitPairs(fixed, moving, seed), gate_mm);
                    int matched = static_cast<int>(std::count_if(index.begin(), index.end(), [](int x) { return x >= 0; }));
                    if (matched < 3) continue;
                    std::tie(index, sum2) = assign(fixed, moving, fitPairs(fixed, moving, index), gate_mm);
                    matched = static_cast<int>(std::count_if(index.begin(), index.end(), [](int x) { return x >= 0; }));
                    if (matched < 3) continue;
                    // The RMS of the refitted pairs.
                    const Eigen::Isometry3d t = fitPairs(fixed, moving, index);
                    double s2 = 0.0;
                    for (std::size_t f = 0; f < index.size(); ++f) {
                        if (index[f] >= 0) s2 += (t * moving[static_cast<std::size_t>(index[f])] - fixed[f]).squaredNorm();
                    }
                    const double rms = std::sqrt(s2 / matched);
                    auto it = seen.find(index);
                    if (it == seen.end() || rms < it->second.rms) seen[index] = {rms, t};
                }
            }
        }
    }
    if (seen.empty()) return out;
    const auto count = [](const std::vector<int>& v) {
        return static_cast<int>(std::count_if(v.begin(), v.end(), [](int x) { return x >= 0; }));
    };
    const auto better = [&](const auto& a, const auto& b) {  // more pairs, then lower RMS
        const int ca = count(a.first), cb = count(b.first);
        return ca != cb ? ca > cb : a.second.rms < b.second.rms;
    };
    auto best = seen.begin();
    for (auto it = seen.begin(); it != seen.end(); ++it) {
        if (better(*it, *best)) best = it;
    }
    out.moving_index = best->first;
    out.matched = count(best->first);
    out.rms_mm = best->second.rms;
    // A rival is an assignment with as many pairs that places the fixed points elsewhere (a symmetric
    // layout); one that differs only in which of two coincident moving points it takes (a touch repeated)
    // is the same registration.
    const Eigen::Isometry3d best_inverse = best->second.t.inverse();
    const auto elsewhere = [&](const Eigen::Isometry3d& t) {
        const Eigen::Isometry3d inv = t.inverse();
        double worst = 0.0;
        for (const auto& f : fixed) worst = std::max(worst, (inv * f - best_inverse * f).norm());
        return worst > gate_mm;
    };
    double second = std::numeric_limits<double>::infinity();
    for (auto it = seen.begin(); it != seen.end(); ++it) {
        if (it != best && count(it->first) == out.matched && elsewhere(it->second.t)) second = std::min(second, it->second.rms);
    }
    if (std::isfinite(second)) {
        out.second_rms_mm = second;
        out.ambiguous = second < std::max(2.0 * out.rms_mm, ambiguity_mm);
    }
    return out;
}

}  // namespace trident::registration
