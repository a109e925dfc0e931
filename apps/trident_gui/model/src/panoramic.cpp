#include "trident/gui/panoramic.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace trident::gui {

namespace {

// Trilinear HU at an LPS point; -1000 outside.
double sample(const Volume& v, const Eigen::Matrix3d& to_index, const Eigen::Vector3d& p) {
    const Eigen::Vector3d ijk = to_index * (p - v.origin);
    const double x = ijk.x(), y = ijk.y(), z = ijk.z();
    if (x < 0 || y < 0 || z < 0 || x > v.dims.x() - 1 || y > v.dims.y() - 1 || z > v.dims.z() - 1) return -1000.0;
    const int i = std::min(static_cast<int>(x), v.dims.x() - 2), j = std::min(static_cast<int>(y), v.dims.y() - 2),
              k = std::min(static_cast<int>(z), v.dims.z() - 2);
    const double fx = x - i, fy = y - j, fz = z - k;
    const auto at = [&](int a, int b, int c) {
        return static_cast<double>(
            v.voxels[static_cast<std::size_t>(a) + static_cast<std::size_t>(v.dims.x()) *
                                                       (static_cast<std::size_t>(b) + static_cast<std::size_t>(v.dims.y()) * c)]);
    };
    const double c00 = at(i, j, k) * (1 - fx) + at(i + 1, j, k) * fx;
    const double c10 = at(i, j + 1, k) * (1 - fx) + at(i + 1, j + 1, k) * fx;
    const double c01 = at(i, j, k + 1) * (1 - fx) + at(i + 1, j, k + 1) * fx;
    const double c11 = at(i, j + 1, k + 1) * (1 - fx) + at(i + 1, j + 1, k + 1) * fx;
    return (c00 * (1 - fy) + c10 * fy) * (1 - fz) + (c01 * (1 - fy) + c11 * fy) * fz;
}

Eigen::Matrix3d indexMatrix(const Volume& v) {
    return v.spacing.cwiseInverse().asDiagonal() * v.direction.inverse();
}

}  // namespace

std::optional<ArchCurve> fitArch(const Volume& v, double threshold_hu, double step_mm) {
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min;
    std::size_t n = 0;
    const int stride = std::max(1, static_cast<int>(std::lround(0.6 / v.spacing.minCoeff())));
    for (int k = 0; k < v.dims.z(); k += stride) {
        for (int j = 0; j < v.dims.y(); j += stride) {
            for (int i = 0; i < v.dims.x(); i += stride) {
                const auto idx = static_cast<std::size_t>(i) +
                                 static_cast<std::size_t>(v.dims.x()) *
                                     (static_cast<std::size_t>(j) + static_cast<std::size_t>(v.dims.y()) * k);
                if (v.voxels[idx] < threshold_hu) continue;
                const Eigen::Vector3d p = v.origin + v.direction * v.spacing.cwiseProduct(Eigen::Vector3d(i, j, k));
                const Eigen::Vector3d row(p.x() * p.x(), p.x(), 1.0);
                ata += row * row.transpose();
                atb += row * p.y();
                x_min = std::min(x_min, p.x());
                x_max = std::max(x_max, p.x());
                ++n;
            }
        }
    }
    if (n < 100) return std::nullopt;
    const Eigen::Vector3d abc = ata.ldlt().solve(atb);
    ArchCurve arch;
    arch.a = abc.x();
    arch.b = abc.y();
    arch.c = abc.z();
    arch.x_min = x_min;
    arch.x_max = x_max;
    arch.step_mm = step_mm;
    // Equal arc-length samples.
    const auto y = [&](double x) { return arch.a * x * x + arch.b * x + arch.c; };
    Eigen::Vector2d last(x_min, y(x_min));
    arch.points.push_back(last);
    double travelled = 0;
    for (double x = x_min; x <= x_max; x += 0.01) {
        const Eigen::Vector2d q(x, y(x));
        travelled += (q - last).norm();
        last = q;
        if (travelled >= step_mm) {
            arch.points.push_back(q);
            travelled = 0;
        }
    }
    return arch;
}

Panoramic makePanoramic(const Volume& v, const ArchCurve& arch, double thickness_mm) {
    Panoramic pano;
    pano.arch = arch;
    pano.pixel_mm = arch.step_mm;
    const Eigen::Vector3d lo = v.origin;
    const Eigen::Vector3d hi = v.origin + v.direction * v.spacing.cwiseProduct((v.dims - Eigen::Vector3i::Ones()).cast<double>());
    pano.z_top = std::max(lo.z(), hi.z());
    const double z_bottom = std::min(lo.z(), hi.z());
    pano.width = static_cast<int>(arch.points.size());
    pano.height = static_cast<int>((pano.z_top - z_bottom) / pano.pixel_mm) + 1;
    pano.hu.assign(static_cast<std::size_t>(pano.width) * static_cast<std::size_t>(pano.height), -1000);
    const Eigen::Matrix3d to_index = indexMatrix(v);
    const int layers = 9;
    for (int u = 0; u < pano.width; ++u) {
        const Eigen::Vector2d p = arch.points[static_cast<std::size_t>(u)];
        const Eigen::Vector2d tangent = Eigen::Vector2d(1.0, 2 * arch.a * p.x() + arch.b).normalized();
        const Eigen::Vector2d normal(-tangent.y(), tangent.x());
        for (int r = 0; r < pano.height; ++r) {
            const double z = pano.z_top - r * pano.pixel_mm;
            double sum = 0;
            for (int l = 0; l < layers; ++l) {
                const double off = thickness_mm * (static_cast<double>(l) / (layers - 1) - 0.5);
                const Eigen::Vector2d q = p + off * normal;
                sum += sample(v, to_index, Eigen::Vector3d(q.x(), q.y(), z));
            }
            pano.hu[static_cast<std::size_t>(r) * static_cast<std::size_t>(pano.width) + static_cast<std::size_t>(u)] =
                static_cast<std::int16_t>(std::lround(sum / layers));
        }
    }
    return pano;
}

Eigen::Vector3d Panoramic::locate(const Eigen::Vector3d& p) const {
    double best = std::numeric_limits<double>::infinity();
    int best_u = 0;
    for (int u = 0; u < width; ++u) {
        const double d = (arch.points[static_cast<std::size_t>(u)] - Eigen::Vector2d(p.x(), p.y())).squaredNorm();
        if (d < best) {
            best = d;
            best_u = u;
        }
    }
    return {static_cast<double>(best_u), (z_top - p.z()) / pixel_mm, std::sqrt(best)};
}

}  // namespace trident::gui
