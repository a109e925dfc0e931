// Fiducial bead detection: threshold, 26-connected components, local background, intensity-weighted
// sub-voxel centroid, size / shape filters and a noise-based localisation uncertainty (beads.hpp).
#include "trident/registration/beads.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "trident/registration/refusal.hpp"

namespace trident::registration {
namespace {

constexpr std::size_t kMaxRejectedMessages = 100;


double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

void validate(const Volume& volume, const BeadDetectionOptions& o) {
    const auto fail = [](const std::string& m) { throw RegistrationRefused(RefusalReason::INVALID_INPUT, m); };
    if ((volume.dims.array() <= 0).any()) fail("the volume is empty (dimensions must be positive)");
    const auto n = static_cast<std::size_t>(volume.dims.x()) * static_cast<std::size_t>(volume.dims.y()) *
                   static_cast<std::size_t>(volume.dims.z());
    if (volume.voxels.size() != n) {
        fail("the volume holds " + std::to_string(volume.voxels.size()) + " voxels, its dimensions say " + std::to_string(n));
    }
    if (!volume.spacing.allFinite() || (volume.spacing.array() <= 0).any()) fail("the voxel spacing must be positive");
    if (!volume.origin.allFinite() || !volume.direction.allFinite()) fail("the volume geometry is not finite");
    if (!std::isfinite(o.threshold_hu)) fail("the bead threshold must be finite");
    if (!(o.bead_diameter_mm > 0.0) || !std::isfinite(o.bead_diameter_mm)) fail("the bead diameter must be positive");
    if (!(o.size_tolerance >= 0.0 && o.size_tolerance < 1.0)) fail("the size tolerance must be in [0, 1)");
    if (!(o.min_sphericity >= 0.0 && o.min_sphericity <= 1.0)) fail("the minimum sphericity must be in [0, 1]");
}

}  // namespace

BeadDetection detectBeads(const trident::Volume& volume, const BeadDetectionOptions& options) {
    validate(volume, options);
    const int nx = volume.dims.x(), ny = volume.dims.y(), nz = volume.dims.z();
    const auto at = [&](int i, int j, int k) {
        return static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * static_cast<std::size_t>(k));
    };
    const Eigen::Vector3d s = volume.spacing;
    const double smax = s.maxCoeff();
    const double voxel_volume = s.prod();
    const double thr = options.threshold_hu;
    const double d_nominal = options.bead_diameter_mm;
    const double d_max = d_nominal * (1.0 + options.size_tolerance);
    const double d_min = d_nominal * (1.0 - options.size_tolerance);
    const auto toImage = [&](const Eigen::Vector3d& local) -> Eigen::Vector3d {
        return volume.origin + volume.direction * local;  // local = ijk .* spacing
    };

    BeadDetection out;
    std::size_t rejected_total = 0;
    const auto reject = [&](const Eigen::Vector3d& local, const std::string& why) {
        ++rejected_total;
        if (out.rejected.size() < kMaxRejectedMessages) out.rejected.push_back("blob at " + formatPoint(toImage(local)) + " mm: " + why);
    };

    std::vector<bool> visited(volume.voxels.size(), false);
    std::vector<std::size_t> component, queue;
    for (int k0 = 0; k0 < nz; ++k0) {
        for (int j0 = 0; j0 < ny; ++j0) {
            for (int i0 = 0; i0 < nx; ++i0) {
                const std::size_t seed = at(i0, j0, k0);
                if (visited[seed] || volume.voxels[seed] < thr) continue;
                // 26-connected component of the voxels at or above the threshold.
                component.clear();
                queue.assign(1, seed);
                visited[seed] = true;
                Eigen::Vector3i lo(i0, j0, k0), hi(i0, j0, k0);
                Eigen::Vector3d sum = Eigen::Vector3d::Zero();
                while (!queue.empty()) {
                    const std::size_t v = queue.back();
                    queue.pop_back();
                    component.push_back(v);
                    const int i = static_cast<int>(v % static_cast<std::size_t>(nx));
                    const int j = static_cast<int>((v / static_cast<std::size_t>(nx)) % static_cast<std::size_t>(ny));
                    const int k = static_cast<int>(v / (static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)));
                    const Eigen::Vector3i ijk(i, j, k);
                    lo = lo.cwiseMin(ijk);
                    hi = hi.cwiseMax(ijk);
                    sum += ijk.cast<double>();
                    for (int dk = -1; dk <= 1; ++dk) {
                        for (int dj = -1; dj <= 1; ++dj) {
                            for (int di = -1; di <= 1; ++di) {
                                const int a = i + di, b = j + dj, c = k + dk;
                                if (a < 0 || b < 0 || c < 0 || a >= nx || b >= ny || c >= nz) continue;
                                const std::size_t w = at(a, b, c);
                                if (visited[w] || volume.voxels[w] < thr) continue;
                                visited[w] = true;
                                queue.push_back(w);
                            }
                        }
                    }
                }
                const double count = static_cast<double>(component.size());
                const Eigen::Vector3d c0 = (sum / count).cwiseProduct(s);  // local mm
                const double r_thr = std::cbrt(3.0 * count * voxel_volume / (4.0 * std::numbers::pi));
                if (2.0 * r_thr > 2.0 * d_max) {
                    reject(c0, "too large: " + std::to_string(component.size()) + " voxels above " + formatNumber(thr) +
                                   " HU, equivalent diameter " + formatNumber(2.0 * r_thr) + " mm (beads are " +
                                   formatNumber(d_min) + "-" + formatNumber(d_max) + " mm)");
                    continue;
                }
                const double r_mask = std::max(r_thr, 0.5 * d_nominal) + 2.5 * smax;
                const double extent = ((hi - lo).cast<double>() + Eigen::Vector3d::Ones()).cwiseProduct(s).maxCoeff();
                if (extent > 2.0 * r_mask) {
                    reject(c0, "elongated: it extends " + formatNumber(extent) + " mm (beads are " + formatNumber(d_min) +
                                   "-" + formatNumber(d_max) + " mm)");
                    continue;
                }
                // The local box: refinement mask, background shell and some room for the centre to move.
                const double r_shell_in = r_mask + smax, r_shell_out = r_mask + 3.0 * smax;
                Eigen::Vector3i blo, bhi;
                bool inside = true;
                for (int a = 0; a < 3; ++a) {
                    // The mask (with a voxel of room) must lie inside; the shell may be cut.
                    const double centre = c0(a) / s(a);
                    const double need = (r_mask + smax) / s(a);
                    if (centre - need < 0.0 || centre + need > volume.dims(a) - 1.0) inside = false;
                    const double half = (r_shell_out + smax) / s(a);
                    blo(a) = std::max(0, static_cast<int>(std::floor(centre - half)));
                    bhi(a) = std::min(volume.dims(a) - 1, static_cast<int>(std::ceil(centre + half)));
                }
                if (!inside) {
                    reject(c0, "touches the volume edge (its surroundings are cut off)");
                    continue;
                }
                const Eigen::Vector3i bn = bhi - blo + Eigen::Vector3i::Ones();
                const auto local = [&](int i, int j, int k) {
                    return static_cast<std::size_t>(i - blo.x()) +
                           static_cast<std::size_t>(bn.x()) * (static_cast<std::size_t>(j - blo.y()) +
                                                                static_cast<std::size_t>(bn.y()) * static_cast<std::size_t>(k - blo.z()));
                };
                // 0 background / partial volume, 1 this blob, 2 another bright blob (excluded).
                std::vector<std::uint8_t> state(static_cast<std::size_t>(bn.prod()), 0);
                for (int k = blo.z(); k <= bhi.z(); ++k)
                    for (int j = blo.y(); j <= bhi.y(); ++j)
                        for (int i = blo.x(); i <= bhi.x(); ++i)
                            if (volume.voxels[at(i, j, k)] >= thr) state[local(i, j, k)] = 2;
                double peak = -1e300;
                for (const std::size_t v : component) {
                    const int i = static_cast<int>(v % static_cast<std::size_t>(nx));
                    const int j = static_cast<int>((v / static_cast<std::size_t>(nx)) % static_cast<std::size_t>(ny));
                    const int k = static_cast<int>(v / (static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)));
                    state[local(i, j, k)] = 1;
                    peak = std::max(peak, static_cast<double>(volume.voxels[v]));
                }
                const auto each = [&](auto&& f) {  // f(local mm position, HU, state)
                    for (int k = blo.z(); k <= bhi.z(); ++k)
                        for (int j = blo.y(); j <= bhi.y(); ++j)
                            for (int i = blo.x(); i <= bhi.x(); ++i)
                                f(Eigen::Vector3d(i * s.x(), j * s.y(), k * s.z()),
                                  static_cast<double>(volume.voxels[at(i, j, k)]), state[local(i, j, k)]);
                };
                // Local background and noise from the shell (median and MAD).
                std::vector<double> shell;
                each([&](const Eigen::Vector3d& p, double hu, std::uint8_t st) {
                    const double d = (p - c0).norm();
                    if (st == 0 && d > r_shell_in && d <= r_shell_out) shell.push_back(hu);
                });
                const double background = median(shell);
                for (auto& v : shell) v = std::abs(v - background);
                const double sigma_noise = 1.4826 * median(shell);
                if (!(peak - background > 0.0)) {
                    reject(c0, "no contrast against its surroundings (background " + formatNumber(background) + " HU)");
                    continue;
                }
                // Intensity-weighted centroid over the mask, recentred a few times.
                Eigen::Vector3d c = c0;
                double wsum = 0.0;
                bool ok = true;
                for (int it = 0; it < 4 && ok; ++it) {
                    Eigen::Vector3d acc = Eigen::Vector3d::Zero();
                    wsum = 0.0;
                    each([&](const Eigen::Vector3d& p, double hu, std::uint8_t st) {
                        if (st == 2 || (p - c).norm() > r_mask) return;
                        acc += (hu - background) * p;
                        wsum += hu - background;
                    });
                    if (!(wsum > 0.0)) ok = false;
                    else c = acc / wsum;
                }
                if (!ok) {
                    reject(c0, "no positive intensity above the local background");
                    continue;
                }
                // Half-maximum voxels: size and second moments; centroid noise propagation.
                const double half = background + 0.5 * (peak - background);
                double n_half = 0.0;
                Eigen::Vector3d m1 = Eigen::Vector3d::Zero();
                Eigen::Matrix3d m2 = Eigen::Matrix3d::Zero();
                Eigen::Vector3d spread2 = Eigen::Vector3d::Zero();
                each([&](const Eigen::Vector3d& p, double hu, std::uint8_t st) {
                    if (st == 2 || (p - c).norm() > r_mask) return;
                    spread2 += (p - c).cwiseAbs2();
                    if (hu >= half) {
                        n_half += 1.0;
                        m1 += p;
                        m2 += p * p.transpose();
                    }
                });
                DetectedBead bead;
                bead.center_mm = toImage(c);
                bead.peak_hu = peak;
                bead.volume_mm3 = n_half * voxel_volume;
                bead.equivalent_diameter_mm = std::cbrt(6.0 * bead.volume_mm3 / std::numbers::pi);
                if (n_half >= 1.0) {
                    const Eigen::Vector3d mean = m1 / n_half;
                    Eigen::Matrix3d cov = m2 / n_half - mean * mean.transpose();
                    cov.diagonal() += s.cwiseAbs2() / 12.0;  // each voxel's own extent
                    const Eigen::Vector3d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues().cwiseMax(1e-12);
                    const double v_ellipsoid = 4.0 / 3.0 * std::numbers::pi * std::sqrt(125.0 * lambda.prod());
                    bead.sphericity = std::sqrt(lambda.minCoeff() / lambda.maxCoeff()) * std::min(1.0, bead.volume_mm3 / v_ellipsoid);
                }
                const Eigen::Vector3d var = sigma_noise * sigma_noise * spread2 / (wsum * wsum) +
                                            (0.01 * s).cwiseAbs2();
                bead.uncertainty_mm = std::sqrt(var.sum());
                if (bead.equivalent_diameter_mm < d_min || bead.equivalent_diameter_mm > d_max) {
                    reject(c, "equivalent diameter " + formatNumber(bead.equivalent_diameter_mm) + " mm outside " +
                                  formatNumber(d_min) + "-" + formatNumber(d_max) + " mm");
                    continue;
                }
                if (bead.sphericity < options.min_sphericity) {
                    reject(c, "not spherical: sphericity " + formatNumber(bead.sphericity) + " (at least " +
                                  formatNumber(options.min_sphericity) + ")");
                    continue;
                }
                out.beads.push_back(bead);
            }
        }
    }
    if (rejected_total > out.rejected.size()) {
        out.rejected.push_back("... and " + std::to_string(rejected_total - out.rejected.size()) + " more blobs rejected");
    }
    return out;
}

}  // namespace trident::registration
