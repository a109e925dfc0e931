// Slice geometry: sort along the slice normal, detect tilt / uneven spacing / missing slices / duplicates /
// mixed orientations, and choose the regular LPS grid; plus the resampler onto that grid.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>

#include "internal.hpp"

// GCC 12 warns falsely on `"literal" + std::string` at -O3 (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

namespace trident::dicom::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDirectionTol = 1e-3;  // IOP components (unitless): same orientation
constexpr double kDuplicateTol = 0.01;  // mm along the normal: same slice position

std::string fmt(double v, int digits = 2) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

// A length in mm for a message: 3 decimals, or 2 significant digits below 0.01 mm.
std::string mm(double v) {
    char b[64];
    std::snprintf(b, sizeof b, std::abs(v) >= 0.01 || v == 0 ? "%.3f" : "%.2g", v);
    return b;
}

std::string vec(const Eigen::Vector3d& v) {
    char b[128];
    std::snprintf(b, sizeof b, "[%.4f, %.4f, %.4f]", v.x(), v.y(), v.z());
    return b;
}

// Float rounding: scanners commonly compute positions in single precision before writing them (the pydicom
// test series 77654033/CT2 writes -128.100006, float32(-128.1), to six decimals), so a value's digits past
// float32 resolution are noise: half an ulp, |x| * 2^-24, is added to every value's uncertainty.
constexpr double kFloat32HalfUlp = 5.9604644775390625e-8;
// Departures from the regular grid below this (mm) are not worth a note (1/200 of a 0.2 mm voxel).
constexpr double kNoteworthy = 1e-3;
// The most a slice may be moved onto the regular grid, as a share of the voxel (gap, pixel spacing).
constexpr double kVoxelShare = 0.1;

// The precision one attribute (IPP, IOP, GridFrameOffsetVector) is written with in a series: the finest
// quantum and the most significant digits among its values.
struct WriterPrecision {
    double finest = std::numeric_limits<double>::infinity();
    int most_significant = 0;
    void add(const Written& v) {
        if (v.quantum > 0) finest = std::min(finest, v.quantum);
        most_significant = std::max(most_significant, v.significant);
    }
};

// How far the true value may lie from the one written (mm, or unitless for IOP): half a unit in its last
// digit, plus float32 rounding. A %g-style writer drops trailing zeros, and the point with them: a value
// written without a decimal point, or with fewer significant digits than the writer uses elsewhere in the
// series and a coarser quantum ("-112" or "2.5" among "12.54" and "-0.4517"), is as precise as the writer's
// digits at its magnitude (no finer than its finest quantum, no coarser than its own). If no value of the
// attribute has a decimal point, the writer writes integers and they are exact (see Written).
double uncertainty(const Written& v, const WriterPrecision& w) {
    double q = v.quantum;
    const bool finest_known = std::isfinite(w.finest);
    if (finest_known && (q == 0 || (q > w.finest && v.significant < w.most_significant))) {
        q = std::max(w.finest, v.significant > 0 ? std::pow(10.0, v.exponent - w.most_significant + 1) : 0.0);
        if (v.quantum > 0) q = std::min(q, v.quantum);
    }
    return 0.5 * q + std::abs(v.value) * kFloat32HalfUlp;
}

// How far, at most, the kept slices may lie from a regular grid while still being one, given the stored
// precision (see docs/dicom.md, "Regular or resampled"):
//  - each position coordinate is uncertain by e_i (uncertainty() above); along a unit vector u that is
//    sum |u_i| e_i;
//  - the row and column directions are each uncertain by d = 2 |(uncertainty of their 3 components)| (the
//    factor 2 covers the Gram-Schmidt step that makes them orthonormal); an unsheared stack of extent L
//    then shows an in-plane drift of up to L d across it (half of it against the fitted middle) and a
//    second-order error along the normal of L d^2;
//  - a classic multi-frame position (IPP + offset * normal) adds the offset's uncertainty along the normal
//    and |offset| d across it.
// The departures are measured against the minimax grid (see fitRegular), which lies no farther from the
// stored positions than the true grid does: a true regular grid, written with these digits, always passes.
struct Tolerance {
    double normal = 0, in_plane = 0;
    double direction = 0;  // d: of the row and column unit vectors
};

Tolerance tolerance(const std::vector<Frame>& frames, const std::vector<std::size_t>& order, const Eigen::Vector3d& r,
                    const Eigen::Vector3d& c, const Eigen::Vector3d& n, double extent) {
    WriterPrecision ipp, iop, grid;
    for (std::size_t i : order) {
        for (const auto& v : frames[i].ipp) ipp.add(v);
        for (const auto& v : frames[i].iop) iop.add(v);
        grid.add(frames[i].grid_offset);
    }
    double d = 0;
    for (std::size_t i : order) {
        const auto& o = frames[i].iop;
        double row = 0, col = 0;
        for (int j = 0; j < 3; ++j) {
            row += std::pow(uncertainty(o[static_cast<std::size_t>(j)], iop), 2);
            col += std::pow(uncertainty(o[static_cast<std::size_t>(j + 3)], iop), 2);
        }
        d = std::max(d, 2.0 * std::sqrt(std::max(row, col)));
    }
    Tolerance t;
    t.direction = d;
    for (std::size_t i : order) {
        const Frame& f = frames[i];
        Eigen::Vector3d e;
        for (int j = 0; j < 3; ++j) e[j] = uncertainty(f.ipp[static_cast<std::size_t>(j)], ipp);
        const double offset = uncertainty(f.grid_offset, grid);
        const double across = std::abs(f.grid_offset.value) * d;
        t.normal = std::max(t.normal, n.cwiseAbs().dot(e) + offset);
        t.in_plane = std::max(t.in_plane, std::max(r.cwiseAbs().dot(e), c.cwiseAbs().dot(e)) + offset + across);
    }
    t.normal += extent * d * d;
    t.in_plane += 0.5 * extent * d;
    return t;
}

// The regular grid nearest the slices along the normal in the minimax sense: offset a and spacing b
// minimising max_k |d_k - (a + k b)| over the sorted distances d_k, k = 0..m-1; returns that maximum.
// Its width W(b) = max_k (d_k - k b) - min_k (d_k - k b) is convex in b and, for b below the smallest gap
// (above the largest), falls (rises), so the best b lies between them: golden-section search.
double fitRegular(const std::vector<double>& d, double lo, double hi, double& a, double& b) {
    const auto width = [&](double slope, double* mid) {
        double wmin = std::numeric_limits<double>::max(), wmax = std::numeric_limits<double>::lowest();
        for (std::size_t k = 0; k < d.size(); ++k) {
            const double w = d[k] - slope * static_cast<double>(k);
            wmin = std::min(wmin, w);
            wmax = std::max(wmax, w);
        }
        if (mid) *mid = 0.5 * (wmin + wmax);
        return wmax - wmin;
    };
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double f1 = width(x1, nullptr), f2 = width(x2, nullptr);
    for (int it = 0; it < 200 && hi - lo > 1e-15 * (1.0 + std::abs(hi)); ++it) {
        if (f1 <= f2) {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = width(x1, nullptr);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = width(x2, nullptr);
        }
    }
    b = 0.5 * (lo + hi);
    return 0.5 * width(b, &a);
}

// The slice (index into d) farthest from the least-squares line through the distances d_k against k: where
// a series is uneven (a single outlier pulls this line less than the minimax one, so it stands out).
std::size_t farthestFromLeastSquares(const std::vector<double>& d) {
    const std::size_t m = d.size();
    const double km = 0.5 * static_cast<double>(m - 1);
    double sxy = 0, sxx = 0, dm = 0;
    for (double x : d) dm += x / static_cast<double>(m);
    for (std::size_t k = 0; k < m; ++k) {
        sxy += (static_cast<double>(k) - km) * (d[k] - dm);
        sxx += (static_cast<double>(k) - km) * (static_cast<double>(k) - km);
    }
    const double slope = sxy / sxx;
    const auto off = [&](std::size_t k) { return std::abs(d[k] - dm - slope * (static_cast<double>(k) - km)); };
    std::size_t worst = 0;
    for (std::size_t k = 1; k < m; ++k) {
        if (off(k) > off(worst)) worst = k;
    }
    return worst;
}

// The largest change of the row or column unit vector from the first kept frame to another (`which`, an
// index into order).
double largestTurn(const std::vector<Frame>& frames, const std::vector<std::size_t>& order, std::size_t& which) {
    const Frame& first = frames[order.front()];
    double turn = 0;
    for (std::size_t k = 1; k < order.size(); ++k) {
        const Frame& f = frames[order[k]];
        const double t = std::max((f.row_dir - first.row_dir).norm(), (f.col_dir - first.col_dir).norm());
        if (t > turn) {
            turn = t;
            which = k;
        }
    }
    return turn;
}

}  // namespace

Plan planGeometry(const std::vector<Frame>& frames, const LoadOptions& options, double gantry_tilt_tag) {
    Plan p;
    if (frames.empty()) {
        p.refusal = "no images";
        return p;
    }
    for (const auto& f : frames) {
        if (!f.has_geometry) {
            p.refusal = f.file.string() + ": " + f.geometry_problem;
            return p;
        }
    }
    const Frame& f0 = frames.front();
    for (const auto& f : frames) {
        if (f.rows != f0.rows || f.cols != f0.cols || std::abs(f.row_spacing - f0.row_spacing) > 1e-4 ||
            std::abs(f.col_spacing - f0.col_spacing) > 1e-4) {
            p.refusal = "mixed image sizes: " + f0.file.string() + " is " + std::to_string(f0.cols) + "x" +
                        std::to_string(f0.rows) + " at " + fmt(f0.col_spacing, 4) + "x" + fmt(f0.row_spacing, 4) +
                        " mm, " + f.file.string() + " is " + std::to_string(f.cols) + "x" + std::to_string(f.rows) +
                        " at " + fmt(f.col_spacing, 4) + "x" + fmt(f.row_spacing, 4) + " mm";
            return p;
        }
    }
    // Orientation groups (a localizer series often holds three).
    std::vector<std::pair<const Frame*, int>> groups;
    for (const auto& f : frames) {
        bool found = false;
        for (auto& [g, n] : groups) {
            if ((g->row_dir - f.row_dir).cwiseAbs().maxCoeff() < kDirectionTol &&
                (g->col_dir - f.col_dir).cwiseAbs().maxCoeff() < kDirectionTol) {
                ++n;
                found = true;
                break;
            }
        }
        if (!found) groups.emplace_back(&f, 1);
    }
    if (groups.size() > 1) {
        std::string s = "mixed orientations in one series (" + std::to_string(groups.size()) + " different ImageOrientationPatient):";
        for (const auto& [g, n] : groups) s += " " + std::to_string(n) + " image(s) like " + g->file.filename().string() + " row " + vec(g->row_dir) + " col " + vec(g->col_dir) + ";";
        s.pop_back();
        p.refusal = s;
        return p;
    }
    Eigen::Vector3d r = f0.row_dir, c = f0.col_dir;
    if (std::abs(r.norm() - 1) > 1e-2 || std::abs(c.norm() - 1) > 1e-2 || std::abs(r.dot(c)) > 1e-2) {
        p.refusal = f0.file.string() + ": ImageOrientationPatient (0020,0037) is not two orthogonal unit vectors: row " +
                    vec(r) + ", col " + vec(c);
        return p;
    }
    r.normalize();
    c = (c - c.dot(r) * r).normalized();
    const Eigen::Vector3d n = r.cross(c);

    // Sort along the normal; ties by instance number.
    std::vector<std::size_t> idx(frames.size());
    std::iota(idx.begin(), idx.end(), std::size_t{0});
    std::vector<double> dist(frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) dist[i] = frames[i].position.dot(n);
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
        if (std::abs(dist[a] - dist[b]) > kDuplicateTol) return dist[a] < dist[b];
        return frames[a].instance < frames[b].instance;
    });
    // Duplicate positions: keep the first (lowest instance number) of each position.
    int duplicates = 0;
    std::string dup_examples;
    for (std::size_t i : idx) {
        if (!p.order.empty() && std::abs(dist[i] - dist[p.order.back()]) <= kDuplicateTol) {
            if (duplicates++ < 3) {
                const Frame& kept = frames[p.order.back()];
                dup_examples += " " + frames[i].file.filename().string() +
                                (frames[i].frame ? "#" + std::to_string(frames[i].frame) : "") + " duplicates " +
                                kept.file.filename().string() + (kept.frame ? "#" + std::to_string(kept.frame) : "") +
                                " at " + fmt(dist[i], 3) + " mm;";
            }
            continue;
        }
        p.order.push_back(i);
    }
    if (duplicates > 0) {
        dup_examples.pop_back();
        p.warnings.push_back("duplicate slice positions: " + std::to_string(duplicates) +
                             " image(s) dropped, the first of each position kept:" + dup_examples);
    }

    const std::size_t m = p.order.size();
    const Frame& first = frames[p.order.front()];
    p.d.resize(m);
    p.offset.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
        const Eigen::Vector3d delta = frames[p.order[k]].position - first.position;
        p.d[k] = dist[p.order[k]] - dist[p.order.front()];
        p.offset[k] = Eigen::Vector2d(delta.dot(r), delta.dot(c));
    }
    const double col_sp = first.col_spacing, row_sp = first.row_spacing;
    p.direction.col(0) = r;
    p.direction.col(1) = c;
    p.direction.col(2) = n;
    if (m == 1) {
        p.dims = Eigen::Vector3i(first.cols, first.rows, 1);
        p.spacing = Eigen::Vector3d(col_sp, row_sp, first.thickness > 0 ? first.thickness : 1.0);
        p.origin = first.position;
        if (first.thickness <= 0) p.warnings.push_back("single slice without SliceThickness: slice spacing set to 1 mm");
        return p;
    }
    std::vector<double> gaps(m - 1);
    for (std::size_t k = 0; k + 1 < m; ++k) gaps[k] = p.d[k + 1] - p.d[k];
    const auto [min_it, max_it] = std::minmax_element(gaps.begin(), gaps.end());
    p.min_gap = *min_it;
    p.max_gap = *max_it;
    std::vector<double> sorted = gaps;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    const double median = sorted[sorted.size() / 2];
    const double extent = p.d.back();
    p.tilt_deg = std::atan2(p.offset.back().norm(), extent) * 180.0 / kPi;
    const std::string tilt = p.tilt_deg >= 0.01 ? fmt(p.tilt_deg) : mm(p.tilt_deg);  // small tilts: 2 digits
    const int gap_digits = p.max_gap - p.min_gap >= 0.01 ? 2 : 4;                      // small differences: 4

    // Regular or not: the slices against the nearest regular grid, within what the stored digits allow.
    // Whatever the digits, a slice is never moved by more than a tenth of a voxel without resampling: a
    // writer whose values happen to be short (a 0.2 mm grid written "-27.9") shows only 0.05 mm of precision.
    const Tolerance digits = tolerance(frames, p.order, r, c, n, extent);
    Tolerance tol = digits;
    tol.normal = std::min(digits.normal, kVoxelShare * median);
    tol.in_plane = std::min(digits.in_plane, kVoxelShare * std::min(col_sp, row_sp));
    p.tolerance_normal = tol.normal;
    p.tolerance_in_plane = tol.in_plane;
    const auto allowed = [](double applied, double from_digits, const char* voxel) {
        if (applied >= from_digits) return mm(applied) + " mm their stored precision allows";
        return mm(applied) + " mm allowed (a tenth of the " + voxel + "; the stored digits alone would allow " +
               mm(from_digits) + " mm)";
    };
    double a = 0, b = median;
    p.departure_normal = fitRegular(p.d, p.min_gap, p.max_gap, a, b);
    double ulo = p.offset[0].x(), uhi = ulo, vlo = p.offset[0].y(), vhi = vlo;
    for (const auto& o : p.offset) {
        ulo = std::min(ulo, o.x());
        uhi = std::max(uhi, o.x());
        vlo = std::min(vlo, o.y());
        vhi = std::max(vhi, o.y());
    }
    p.departure_in_plane = 0.5 * std::max(uhi - ulo, vhi - vlo);
    const bool tilted = p.departure_in_plane > tol.in_plane;
    const bool uneven = p.departure_normal > tol.normal;
    const auto name = [&](std::size_t k) {
        const Frame& f = frames[p.order[k]];
        return f.file.filename().string() + (f.frame ? "#" + std::to_string(f.frame) : "");
    };
    // Orientations that agree within 1e-3 but not within their digits (2 d: both are rounded): the slices
    // are not quite parallel, and the volume takes the first's orientation for all.
    std::size_t turned = 0;
    const double turn = largestTurn(frames, p.order, turned);
    const double reach = std::hypot((first.cols - 1) * first.col_spacing, (first.rows - 1) * first.row_spacing);
    if (turn > 2 * tol.direction && turn * reach > kNoteworthy) {
        p.warnings.push_back("slices not parallel within their stored precision: the ImageOrientationPatient of " +
                             name(turned) + " differs from that of " + name(0) + " by " +
                             mm(2 * std::asin(std::min(1.0, turn / 2)) * 180.0 / kPi) +
                             " deg; the volume uses the first's orientation, which moves that slice's far pixels by up to " +
                             mm(turn * reach) + " mm");
    }

    // Missing slices: a gap about an integer multiple (>= 2) of the usual one.
    int missing = 0;
    std::string missing_examples;
    for (std::size_t k = 0; k + 1 < m; ++k) {
        const double ratio = gaps[k] / median;
        const long times = std::lround(ratio);
        if (times >= 2 && std::abs(ratio - static_cast<double>(times)) < 0.1) {
            missing += static_cast<int>(times - 1);
            if (missing_examples.size() < 200) {
                missing_examples += " " + std::to_string(times - 1) + " between " + name(k) + " and " + name(k + 1) +
                                    " (gap " + fmt(gaps[k]) + " mm);";
            }
        }
    }
    if (missing > 0) {
        missing_examples.pop_back();
        p.warnings.push_back("missing slices: about " + std::to_string(missing) + " (usual gap " + fmt(median) +
                             " mm):" + missing_examples);
    }
    if (tilted) {
        p.warnings.push_back("gantry tilt: the slice stack is sheared by " + tilt +
                             " deg from the slice normal (GantryDetectorTilt tag " + fmt(gantry_tilt_tag, 1) +
                             " deg); the last slice " + name(m - 1) + " lies " + fmt(p.offset.back().norm(), 3) +
                             " mm in plane from the first " + name(0) + ", the slice origins up to " +
                             mm(p.departure_in_plane) + " mm off a common normal line, beyond the " +
                             allowed(tol.in_plane, digits.in_plane, "pixel spacing"));
    } else if (std::abs(gantry_tilt_tag) > 0.01) {
        p.warnings.push_back("GantryDetectorTilt is " + fmt(gantry_tilt_tag, 1) +
                             " deg but the slice positions lie on the slice normal (no shear to correct)");
    }
    if (uneven) {
        const std::size_t lo = static_cast<std::size_t>(min_it - gaps.begin());
        const std::size_t hi = static_cast<std::size_t>(max_it - gaps.begin());
        const std::size_t worst = farthestFromLeastSquares(p.d);
        p.warnings.push_back("uneven slice spacing: gaps " + fmt(p.min_gap, gap_digits) + " to " +
                             fmt(p.max_gap, gap_digits) +
                             " mm along the slice normal (smallest between " + name(lo) + " and " + name(lo + 1) +
                             ", largest between " + name(hi) + " and " + name(hi + 1) + "); the slices lie up to " + mm(p.departure_normal) +
                             " mm from the nearest regular grid (farthest " + name(worst) + "), beyond the " +
                             allowed(tol.normal, digits.normal, "median gap"));
    }
    if (p.min_gap < 0.5 * (first.thickness > 0 ? first.thickness : 0)) {
        p.warnings.push_back("slices overlap: smallest gap " + fmt(p.min_gap) + " mm, SliceThickness " +
                             fmt(first.thickness) + " mm");
    }

    // Within the tolerance a direction is regular: the slices are put on the fitted grid (along the normal:
    // offset a and spacing b; in plane: the middle of the origins' spread), their voxels unchanged.
    Eigen::Vector3d base = first.position;
    if (!uneven) {
        base += a * n;
        for (std::size_t k = 0; k < m; ++k) p.d[k] = b * static_cast<double>(k);
    }
    if (!tilted) {
        base += 0.5 * (ulo + uhi) * r + 0.5 * (vlo + vhi) * c;
        for (auto& o : p.offset) o.setZero();
    }
    const double span = p.d.back();
    if (!tilted && !uneven) {
        p.dims = Eigen::Vector3i(first.cols, first.rows, static_cast<int>(m));
        p.spacing = Eigen::Vector3d(col_sp, row_sp, b);
        p.origin = base;
        if (std::max(p.departure_normal, p.departure_in_plane) > kNoteworthy) {
            p.warnings.push_back("slice positions on a regular grid within their stored precision: slice spacing " +
                                 fmt(b, 4) + " mm fitted to the positions (gaps " + fmt(p.min_gap, 3) + " to " +
                                 fmt(p.max_gap, 3) + " mm), largest departure " + mm(p.departure_normal) +
                                 " mm along the normal and " + mm(p.departure_in_plane) + " mm in plane (tolerance " +
                                 mm(tol.normal) + " and " + mm(tol.in_plane) +
                                 " mm); original voxels, not resampled");
        }
        return p;
    }
    const auto why = [&](const char* shear_note) {
        return std::string(tilted ? "gantry tilt " + tilt + " deg" + shear_note : "") +
               (tilted && uneven ? " and " : "") +
               (uneven ? "uneven slice spacing " + fmt(p.min_gap, gap_digits) + "-" + fmt(p.max_gap, gap_digits) + " mm"
                       : "");
    };
    if (!options.allow_resample) {
        p.refusal = "refused: " + why("") + " would need resampling, which is disabled";
        return p;
    }
    // Regular grid: axes row, column, normal; in plane the bounding box of all (sheared) slices.
    double umin = 0, umax = 0, vmin = 0, vmax = 0;
    for (std::size_t k = 0; k < m; ++k) {
        umin = std::min(umin, p.offset[k].x());
        vmin = std::min(vmin, p.offset[k].y());
        umax = std::max(umax, p.offset[k].x());
        vmax = std::max(vmax, p.offset[k].y());
    }
    umax += (first.cols - 1) * col_sp;
    vmax += (first.rows - 1) * row_sp;
    // On the first slice's pixel lattice, so that it (and any slice not sheared) is sampled exactly.
    const double i_lo = std::floor(umin / col_sp + 1e-6), i_hi = std::ceil(umax / col_sp - 1e-6);
    const double j_lo = std::floor(vmin / row_sp + 1e-6), j_hi = std::ceil(vmax / row_sp - 1e-6);
    umin = i_lo * col_sp;
    vmin = j_lo * row_sp;
    // Along the normal: the fitted spacing if the gaps are regular (the grid planes are the slices), else
    // the median gap.
    const double step = options.slice_spacing_mm > 0 ? options.slice_spacing_mm : uneven ? median : b;
    const int nz = std::max(2, static_cast<int>(std::lround(span / step)) + 1);
    const int nx = static_cast<int>(i_hi - i_lo) + 1;
    const int ny = static_cast<int>(j_hi - j_lo) + 1;
    if (static_cast<double>(nx) * ny * nz > 1.0e9) {
        p.refusal = "resampled grid of " + std::to_string(nx) + "x" + std::to_string(ny) + "x" + std::to_string(nz) +
                    " voxels is too large";
        return p;
    }
    p.u0 = umin;
    p.v0 = vmin;
    p.dims = Eigen::Vector3i(nx, ny, nz);
    p.spacing = Eigen::Vector3d(col_sp, row_sp, span / (nz - 1));
    p.origin = base + umin * r + vmin * c;
    p.resample = true;
    p.warnings.push_back("resampled onto a regular grid (" + std::to_string(nx) + "x" + std::to_string(ny) + "x" +
                         std::to_string(nz) + ", slice spacing " + fmt(p.spacing.z(), 3) +
                         " mm along the slice normal) for " + why(" (shear removed)") +
                         "; trilinear interpolation between the acquired slices");
    return p;
}

std::vector<std::int16_t> resample(const Plan& p, const std::vector<const std::int16_t*>& slices, int rows, int cols,
                                   double row_spacing, double col_spacing, std::int16_t pad) {
    const int nx = p.dims.x(), ny = p.dims.y(), nz = p.dims.z();
    std::vector<std::int16_t> out(static_cast<std::size_t>(nx) * ny * nz, pad);
    const std::size_t m = slices.size();
    // Samples slice s at in-plane grid position (u, v) mm; false outside it (half a pixel of margin).
    auto sample = [&](std::size_t s, double u, double v, double& value) {
        const double x = (u - p.offset[s].x()) / col_spacing, y = (v - p.offset[s].y()) / row_spacing;
        if (x < -0.5 || y < -0.5 || x > cols - 0.5 || y > rows - 0.5) return false;
        const double xc = std::clamp(x, 0.0, cols - 1.0), yc = std::clamp(y, 0.0, rows - 1.0);
        const int x0 = std::min(static_cast<int>(xc), cols - 2 < 0 ? 0 : cols - 2);
        const int y0 = std::min(static_cast<int>(yc), rows - 2 < 0 ? 0 : rows - 2);
        const int x1 = std::min(x0 + 1, cols - 1), y1 = std::min(y0 + 1, rows - 1);
        const double fx = xc - x0, fy = yc - y0;
        const std::int16_t* img = slices[s];
        const auto at = [&](int xx, int yy) { return static_cast<double>(img[static_cast<std::size_t>(yy) * cols + xx]); };
        value = (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) + fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1));
        return true;
    };
    std::size_t s = 0;
    for (int k = 0; k < nz; ++k) {
        const double w = k * p.spacing.z();
        while (s + 2 < m && p.d[s + 1] <= w) ++s;
        const std::size_t s1 = std::min(s + 1, m - 1);
        const double span = p.d[s1] - p.d[s];
        const double t = span > 0 ? std::clamp((w - p.d[s]) / span, 0.0, 1.0) : 0.0;
        for (int j = 0; j < ny; ++j) {
            const double v = p.v0 + j * p.spacing.y();
            std::int16_t* row = out.data() + (static_cast<std::size_t>(k) * ny + j) * nx;
            for (int i = 0; i < nx; ++i) {
                const double u = p.u0 + i * p.spacing.x();
                double a = 0, b = 0;
                const bool ha = sample(s, u, v, a), hb = sample(s1, u, v, b);
                double value;
                if (ha && hb) value = (1 - t) * a + t * b;
                else if (ha && t <= 0.5) value = a;
                else if (hb && t >= 0.5) value = b;
                else continue;
                row[i] = static_cast<std::int16_t>(std::lround(value));
            }
        }
    }
    return out;
}

}  // namespace trident::dicom::detail
