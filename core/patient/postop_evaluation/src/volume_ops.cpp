#include "volume_ops.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace trident::postop_evaluation::detail {

Eigen::Vector3d toIndex(const Volume& v, const Eigen::Vector3d& p) {
    return (v.direction.transpose() * (p - v.origin)).cwiseQuotient(v.spacing);
}

Eigen::Vector3d toPoint(const Volume& v, const Eigen::Vector3d& ijk) {
    return v.origin + v.direction * ijk.cwiseProduct(v.spacing);
}

bool inside(const Volume& v, const Eigen::Vector3d& p) {
    const Eigen::Vector3d f = toIndex(v, p);
    for (int d = 0; d < 3; ++d) {
        if (!(f[d] >= 0.0 && f[d] <= v.dims[d] - 1)) return false;
    }
    return true;
}

double sample(const Volume& v, const Eigen::Vector3d& p, double outside) {
    const Eigen::Vector3d f = toIndex(v, p);
    int i0[3];
    double w[3];
    for (int d = 0; d < 3; ++d) {
        if (!(f[d] >= 0.0 && f[d] <= v.dims[d] - 1)) return outside;
        i0[d] = std::min(static_cast<int>(std::floor(f[d])), std::max(0, v.dims[d] - 2));
        w[d] = f[d] - i0[d];
    }
    const auto at = [&](int a, int b, int c) {
        const int i = std::min(i0[0] + a, v.dims[0] - 1), j = std::min(i0[1] + b, v.dims[1] - 1),
                  k = std::min(i0[2] + c, v.dims[2] - 1);
        return static_cast<double>(
            v.voxels[static_cast<std::size_t>(i) +
                     static_cast<std::size_t>(v.dims[0]) *
                         (static_cast<std::size_t>(j) + static_cast<std::size_t>(v.dims[1]) * static_cast<std::size_t>(k))]);
    };
    double r = 0.0;
    for (int c = 0; c < 2; ++c)
        for (int b = 0; b < 2; ++b)
            for (int a = 0; a < 2; ++a) {
                const double wt = (a ? w[0] : 1 - w[0]) * (b ? w[1] : 1 - w[1]) * (c ? w[2] : 1 - w[2]);
                if (wt > 0.0) r += wt * at(a, b, c);
            }
    return r;
}

Volume crop(const Volume& v, const Eigen::Vector3d& centre, const Eigen::Vector3d& half) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
    for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner = centre + Eigen::Vector3d((c & 1) ? half.x() : -half.x(),
                                                                (c & 2) ? half.y() : -half.y(),
                                                                (c & 4) ? half.z() : -half.z());
        const Eigen::Vector3d f = toIndex(v, corner);
        lo = lo.cwiseMin(f);
        hi = hi.cwiseMax(f);
    }
    Volume out;
    out.series_uid = v.series_uid;
    out.modality = v.modality;
    out.spacing = v.spacing;
    out.direction = v.direction;
    Eigen::Vector3i a, b;
    for (int d = 0; d < 3; ++d) {
        a[d] = std::max(0, static_cast<int>(std::ceil(lo[d])));
        b[d] = std::min(v.dims[d] - 1, static_cast<int>(std::floor(hi[d])));
        if (b[d] < a[d]) return out;
    }
    out.dims = b - a + Eigen::Vector3i::Ones();
    out.origin = toPoint(v, a.cast<double>());
    out.voxels.resize(static_cast<std::size_t>(out.dims.prod()));
    std::size_t n = 0;
    for (int k = a.z(); k <= b.z(); ++k)
        for (int j = a.y(); j <= b.y(); ++j)
            for (int i = a.x(); i <= b.x(); ++i) {
                out.voxels[n++] = v.voxels[static_cast<std::size_t>(i) +
                                           static_cast<std::size_t>(v.dims.x()) *
                                               (static_cast<std::size_t>(j) +
                                                static_cast<std::size_t>(v.dims.y()) * static_cast<std::size_t>(k))];
            }
    return out;
}

std::vector<unsigned char> metalMask(const Volume& v, double metal_hu, double margin_mm) {
    const std::size_t n = v.voxels.size();
    std::vector<unsigned char> mask(n, 0);
    std::vector<Eigen::Vector3i> metal;
    const int nx = v.dims.x(), ny = v.dims.y(), nz = v.dims.z();
    for (std::size_t idx = 0; idx < n; ++idx) {
        if (v.voxels[idx] >= metal_hu) {
            const int i = static_cast<int>(idx % static_cast<std::size_t>(nx));
            const int j = static_cast<int>((idx / static_cast<std::size_t>(nx)) % static_cast<std::size_t>(ny));
            const int k = static_cast<int>(idx / (static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)));
            metal.emplace_back(i, j, k);
            mask[idx] = 1;
        }
    }
    if (margin_mm <= 0.0 || metal.empty()) return mask;
    // Spherical structuring element in voxel offsets; stamped at every metal voxel with a metal-free
    // neighbour (the interior adds nothing).
    Eigen::Vector3i r;
    for (int d = 0; d < 3; ++d) r[d] = static_cast<int>(std::ceil(margin_mm / v.spacing[d]));
    std::vector<Eigen::Vector3i> ball;
    for (int c = -r.z(); c <= r.z(); ++c)
        for (int b = -r.y(); b <= r.y(); ++b)
            for (int a = -r.x(); a <= r.x(); ++a) {
                if (Eigen::Vector3d(a, b, c).cwiseProduct(v.spacing).norm() <= margin_mm) ball.emplace_back(a, b, c);
            }
    const std::vector<unsigned char> core = mask;
    const auto at = [&](int i, int j, int k) {
        return static_cast<std::size_t>(i) +
               static_cast<std::size_t>(nx) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * static_cast<std::size_t>(k));
    };
    for (const auto& m : metal) {
        bool surface = false;
        for (int d = 0; d < 3 && !surface; ++d)
            for (int s : {-1, 1}) {
                Eigen::Vector3i q = m;
                q[d] += s;
                if (q[d] < 0 || q[d] >= v.dims[d] || !core[at(q.x(), q.y(), q.z())]) surface = true;
            }
        if (!surface) continue;
        for (const auto& o : ball) {
            const Eigen::Vector3i q = m + o;
            if (q.x() < 0 || q.y() < 0 || q.z() < 0 || q.x() >= nx || q.y() >= ny || q.z() >= nz) continue;
            mask[at(q.x(), q.y(), q.z())] = 1;
        }
    }
    return mask;
}

std::vector<Eigen::Vector3d> cornersAndCentre(const Volume& v) {
    std::vector<Eigen::Vector3d> out;
    const Eigen::Vector3d last = (v.dims - Eigen::Vector3i::Ones()).cast<double>();
    for (int c = 0; c < 8; ++c) {
        out.push_back(toPoint(v, Eigen::Vector3d((c & 1) ? last.x() : 0.0, (c & 2) ? last.y() : 0.0,
                                                 (c & 4) ? last.z() : 0.0)));
    }
    out.push_back(toPoint(v, 0.5 * last));
    return out;
}

std::string num(double v) {
    std::ostringstream s;
    if (std::isfinite(v) && std::abs(v) >= 1e-3) v = std::round(v * 1000.0) / 1000.0;
    s.precision(4);
    s << v;
    return s.str();
}

}  // namespace trident::postop_evaluation::detail
