// Slice geometry: sort along the slice normal, detect tilt / uneven spacing / missing slices / duplicates /
// mixed orientations, and choose the regular LPS grid; plus the resampler onto that grid.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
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
constexpr double kShearTol = 0.01;      // mm in plane: slice origins on the normal line

std::string fmt(double v, int digits = 2) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

std::string vec(const Eigen::Vector3d& v) {
    char b[128];
    std::snprintf(b, sizeof b, "[%.4f, %.4f, %.4f]", v.x(), v.y(), v.z());
    return b;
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
    double max_shear = 0;
    for (std::size_t k = 0; k < m; ++k) {
        const Eigen::Vector3d delta = frames[p.order[k]].position - first.position;
        p.d[k] = dist[p.order[k]] - dist[p.order.front()];
        p.offset[k] = Eigen::Vector2d(delta.dot(r), delta.dot(c));
        max_shear = std::max(max_shear, p.offset[k].norm());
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
    p.min_gap = *std::min_element(gaps.begin(), gaps.end());
    p.max_gap = *std::max_element(gaps.begin(), gaps.end());
    std::vector<double> sorted = gaps;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    const double median = sorted[sorted.size() / 2];
    const double extent = p.d.back();
    p.tilt_deg = std::atan2(p.offset.back().norm(), extent) * 180.0 / kPi;
    const bool tilted = max_shear > kShearTol;
    const bool uneven = p.max_gap - p.min_gap > std::max(0.01, 0.01 * median);

    // Missing slices: a gap about an integer multiple (>= 2) of the usual one.
    int missing = 0;
    std::string missing_examples;
    for (std::size_t k = 0; k + 1 < m; ++k) {
        const double ratio = gaps[k] / median;
        const long times = std::lround(ratio);
        if (times >= 2 && std::abs(ratio - static_cast<double>(times)) < 0.1) {
            missing += static_cast<int>(times - 1);
            if (missing_examples.size() < 200) {
                missing_examples += " " + std::to_string(times - 1) + " between " +
                                    frames[p.order[k]].file.filename().string() + " and " +
                                    frames[p.order[k + 1]].file.filename().string() + " (gap " + fmt(gaps[k]) + " mm);";
            }
        }
    }
    if (missing > 0) {
        missing_examples.pop_back();
        p.warnings.push_back("missing slices: about " + std::to_string(missing) + " (usual gap " + fmt(median) +
                             " mm):" + missing_examples);
    }
    if (tilted) {
        p.warnings.push_back("gantry tilt: the slice stack is sheared by " + fmt(p.tilt_deg) +
                             " deg from the slice normal (GantryDetectorTilt tag " + fmt(gantry_tilt_tag, 1) + " deg)");
    } else if (std::abs(gantry_tilt_tag) > 0.01) {
        p.warnings.push_back("GantryDetectorTilt is " + fmt(gantry_tilt_tag, 1) +
                             " deg but the slice positions lie on the slice normal (no shear to correct)");
    }
    if (uneven) {
        p.warnings.push_back("uneven slice spacing: gaps " + fmt(p.min_gap) + " to " + fmt(p.max_gap) +
                             " mm along the slice normal");
    }
    if (p.min_gap < 0.5 * (first.thickness > 0 ? first.thickness : 0)) {
        p.warnings.push_back("slices overlap: smallest gap " + fmt(p.min_gap) + " mm, SliceThickness " +
                             fmt(first.thickness) + " mm");
    }

    if (!tilted && !uneven) {
        p.dims = Eigen::Vector3i(first.cols, first.rows, static_cast<int>(m));
        p.spacing = Eigen::Vector3d(col_sp, row_sp, extent / static_cast<double>(m - 1));
        p.origin = first.position;
        return p;
    }
    if (!options.allow_resample) {
        p.refusal = std::string("refused: ") + (tilted ? "gantry tilt " + fmt(p.tilt_deg) + " deg" : "") +
                    (tilted && uneven ? " and " : "") +
                    (uneven ? "uneven slice spacing " + fmt(p.min_gap) + "-" + fmt(p.max_gap) + " mm" : "") +
                    " would need resampling, which is disabled";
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
    const double step = options.slice_spacing_mm > 0 ? options.slice_spacing_mm : median;
    const int nz = std::max(2, static_cast<int>(std::lround(extent / step)) + 1);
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
    p.spacing = Eigen::Vector3d(col_sp, row_sp, extent / (nz - 1));
    p.origin = first.position + umin * r + vmin * c;
    p.resample = true;
    p.warnings.push_back("resampled onto a regular grid (" + std::to_string(nx) + "x" + std::to_string(ny) + "x" +
                         std::to_string(nz) + ", slice spacing " + fmt(p.spacing.z(), 3) +
                         " mm along the slice normal" + (tilted ? ", tilt shear removed" : "") +
                         "); trilinear interpolation between the acquired slices");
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
