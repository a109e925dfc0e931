// Enamel segmentation with ITK: threshold, 6-connected components, tooth-size filter, Gaussian
// smoothing of the box around the teeth. The only translation unit that includes ITK.
#include "segmentation.hpp"

#include <itkBinaryThresholdImageFilter.h>
#include <itkConnectedComponentImageFilter.h>
#include <itkImage.h>
#include <itkRelabelComponentImageFilter.h>
#include <itkDiscreteGaussianImageFilter.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "trident/registration/refusal.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::surface_registration::detail {
namespace {

using registration::formatNumber;
using ShortImage = itk::Image<std::int16_t, 3>;
using MaskImage = itk::Image<std::uint8_t, 3>;
using LabelImage = itk::Image<std::uint32_t, 3>;
using FloatImage = itk::Image<float, 3>;

[[noreturn]] void fail(const std::string& field, const std::string& message) {
    throw ConfigError("enamel surface" + (field.empty() ? std::string() : ": " + field), message);
}

void checkOptions(const EnamelSurfaceOptions& o) {
    if (!std::isfinite(o.enamel_threshold_hu)) fail("enamel_threshold_hu", "must be a finite HU value");
    if (!std::isnan(o.surface_level_hu) && !std::isfinite(o.surface_level_hu)) {
        fail("surface_level_hu", "must be a finite HU value, or NaN for the default");
    }
    if (!std::isfinite(o.air_hu) || o.air_hu >= o.enamel_threshold_hu) {
        fail("air_hu", "must be finite and below the enamel threshold, got " + formatNumber(o.air_hu));
    }
    if (!(o.smoothing_sigma_mm >= 0.0 && o.smoothing_sigma_mm <= 5.0)) {
        fail("smoothing_sigma_mm", "expected 0 .. 5 mm, got " + formatNumber(o.smoothing_sigma_mm));
    }
    if (!(o.min_tooth_volume_mm3 > 0.0 && o.max_tooth_volume_mm3 > o.min_tooth_volume_mm3) ||
        !std::isfinite(o.max_tooth_volume_mm3)) {
        fail("min_tooth_volume_mm3", "need 0 < min_tooth_volume_mm3 < max_tooth_volume_mm3, got " +
                                         formatNumber(o.min_tooth_volume_mm3) + " and " +
                                         formatNumber(o.max_tooth_volume_mm3));
    }
    if (!(o.surface_margin_mm >= 0.0 && o.surface_margin_mm <= 10.0)) {
        fail("surface_margin_mm", "expected 0 .. 10 mm, got " + formatNumber(o.surface_margin_mm));
    }
    if (o.roi && (!o.roi->lo.allFinite() || !o.roi->hi.allFinite() || (o.roi->hi - o.roi->lo).minCoeff() <= 0.0)) {
        fail("roi", "needs finite corners with lo < hi on every axis");
    }
}

void checkVolume(const trident::Volume& v) {
    const bool dims_ok = v.dims.minCoeff() > 0;
    const std::size_t expected = dims_ok ? static_cast<std::size_t>(v.dims.x()) * static_cast<std::size_t>(v.dims.y()) *
                                               static_cast<std::size_t>(v.dims.z())
                                         : 0;
    if (!dims_ok || v.voxels.empty()) fail("volume", "the volume is empty (no voxels)");
    if (v.voxels.size() != expected) {
        fail("volume", "the volume holds " + std::to_string(v.voxels.size()) + " voxels, its dimensions say " +
                           std::to_string(expected));
    }
    if (!v.spacing.allFinite() || v.spacing.minCoeff() <= 0.0) fail("volume", "the voxel spacing must be positive");
    if (!v.origin.allFinite() || !v.direction.allFinite() || std::abs(v.direction.determinant()) < 1e-6) {
        fail("volume", "the volume's origin or direction is not finite or not invertible");
    }
}

ShortImage::Pointer toItk(const trident::Volume& v) {
    auto image = ShortImage::New();
    ShortImage::RegionType region;
    ShortImage::SizeType size;
    for (unsigned d = 0; d < 3; ++d) size[d] = static_cast<itk::SizeValueType>(v.dims[static_cast<int>(d)]);
    region.SetSize(size);
    image->SetRegions(region);
    ShortImage::SpacingType spacing;
    for (unsigned d = 0; d < 3; ++d) spacing[d] = v.spacing[static_cast<int>(d)];
    image->SetSpacing(spacing);  // physical sigma for the smoothing; origin and direction are not needed
    image->Allocate();
    std::copy(v.voxels.begin(), v.voxels.end(), image->GetBufferPointer());
    return image;
}

// Voxels outside the ROI are cleared from the mask.
void applyRoi(const trident::Volume& v, const Box& roi, std::uint8_t* mask) {
    const Eigen::Matrix3d a = v.direction * v.spacing.asDiagonal();
    std::size_t n = 0;
    for (int k = 0; k < v.dims.z(); ++k)
        for (int j = 0; j < v.dims.y(); ++j)
            for (int i = 0; i < v.dims.x(); ++i, ++n) {
                if (!mask[n]) continue;
                const Eigen::Vector3d x = v.origin + a * Eigen::Vector3d(i, j, k);
                if ((x - roi.lo).minCoeff() < 0.0 || (roi.hi - x).minCoeff() < 0.0) mask[n] = 0;
            }
}

struct ComponentStats {
    std::size_t voxels = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3i lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
    Eigen::Vector3i hi = Eigen::Vector3i::Constant(-1);
};

}  // namespace

Segmentation segmentEnamel(const trident::Volume& volume, const EnamelSurfaceOptions& options, int margin_voxels) {
    checkOptions(options);
    checkVolume(volume);
    const ShortImage::Pointer image = toItk(volume);

    using Threshold = itk::BinaryThresholdImageFilter<ShortImage, MaskImage>;
    auto threshold = Threshold::New();
    threshold->SetInput(image);
    const double lower = std::ceil(options.enamel_threshold_hu);
    threshold->SetLowerThreshold(static_cast<std::int16_t>(std::clamp(lower, -32768.0, 32767.0)));
    threshold->SetUpperThreshold(std::numeric_limits<std::int16_t>::max());
    threshold->SetInsideValue(1);
    threshold->SetOutsideValue(0);
    threshold->Update();
    MaskImage::Pointer mask = threshold->GetOutput();
    if (options.roi) applyRoi(volume, *options.roi, mask->GetBufferPointer());
    const std::size_t n = volume.voxels.size();
    const std::uint8_t* m = mask->GetBufferPointer();
    if (std::none_of(m, m + n, [](std::uint8_t x) { return x != 0; })) {
        const auto peak = *std::max_element(volume.voxels.begin(), volume.voxels.end());
        fail("", "no enamel: no voxel" + std::string(options.roi ? " inside the ROI" : "") + " at or above " +
                     formatNumber(options.enamel_threshold_hu) + " HU (enamel_threshold_hu); the volume's maximum is " +
                     std::to_string(peak) + " HU");
    }

    using Components = itk::ConnectedComponentImageFilter<MaskImage, LabelImage>;
    auto components = Components::New();
    components->SetInput(mask);
    components->SetFullyConnected(false);  // 6-connected: neighbouring crowns touch at most by corners
    using Relabel = itk::RelabelComponentImageFilter<LabelImage, LabelImage>;
    auto relabel = Relabel::New();
    relabel->SetInput(components->GetOutput());
    relabel->Update();
    const std::uint32_t* lab = relabel->GetOutput()->GetBufferPointer();
    const std::size_t count = relabel->GetNumberOfObjects();

    std::vector<ComponentStats> stats(count + 1);
    {
        std::size_t idx = 0;
        for (int k = 0; k < volume.dims.z(); ++k)
            for (int j = 0; j < volume.dims.y(); ++j)
                for (int i = 0; i < volume.dims.x(); ++i, ++idx) {
                    const std::uint32_t l = lab[idx];
                    if (l == 0) continue;
                    auto& s = stats[l];
                    ++s.voxels;
                    const Eigen::Vector3i ijk(i, j, k);
                    s.sum += ijk.cast<double>();
                    s.lo = s.lo.cwiseMin(ijk);
                    s.hi = s.hi.cwiseMax(ijk);
                }
    }

    const Eigen::Matrix3d a = volume.direction * volume.spacing.asDiagonal();
    const double voxel_mm3 = volume.spacing.prod();
    Segmentation seg;
    std::vector<int> tooth_of(count + 1, -1);
    Eigen::Vector3i lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
    Eigen::Vector3i hi = Eigen::Vector3i::Constant(-1);
    constexpr std::size_t kMaxListed = 100;
    std::size_t unlisted = 0;
    for (std::size_t l = 1; l <= count; ++l) {
        const auto& s = stats[l];
        const double vol = static_cast<double>(s.voxels) * voxel_mm3;
        const Eigen::Vector3d c = volume.origin + a * (s.sum / static_cast<double>(s.voxels));
        std::string why;
        if (vol < options.min_tooth_volume_mm3) {
            why = "too small for a tooth (min_tooth_volume_mm3 " + formatNumber(options.min_tooth_volume_mm3) + ")";
        } else if (vol > options.max_tooth_volume_mm3) {
            why = "too large for a tooth (max_tooth_volume_mm3 " + formatNumber(options.max_tooth_volume_mm3) + ")";
        }
        if (!why.empty()) {
            if (seg.rejected.size() < kMaxListed) {
                seg.rejected.push_back("component at " + registration::formatPoint(c.x(), c.y(), c.z()) + " mm: " +
                                       formatNumber(vol) + " mm^3, " + why);
            } else {
                ++unlisted;
            }
            continue;
        }
        tooth_of[l] = static_cast<int>(seg.teeth.size());
        ToothComponent t;
        t.index = static_cast<int>(seg.teeth.size());
        t.volume_mm3 = vol;
        t.centroid_mm = c;
        seg.teeth.push_back(t);
        lo = lo.cwiseMin(s.lo);
        hi = hi.cwiseMax(s.hi);
    }
    if (unlisted > 0) seg.rejected.push_back("and " + std::to_string(unlisted) + " more components");
    if (seg.teeth.empty()) {
        fail("", "no enamel component of tooth size (" + formatNumber(options.min_tooth_volume_mm3) + " .. " +
                     formatNumber(options.max_tooth_volume_mm3) + " mm^3) at or above " +
                     formatNumber(options.enamel_threshold_hu) + " HU; " + std::to_string(count) +
                     " components were rejected" + (seg.rejected.empty() ? "" : ", e.g. " + seg.rejected.front()));
    }

    // The processing box: the teeth's bounding box plus the margin, clipped to the volume.
    seg.box_lo = (lo.array() - margin_voxels).max(0).matrix();
    const Eigen::Vector3i box_hi = (hi.array() + margin_voxels).min(volume.dims.array() - 1).matrix();
    seg.box_dims = box_hi - seg.box_lo + Eigen::Vector3i::Ones();
    const std::size_t box_n = static_cast<std::size_t>(seg.box_dims.prod());
    seg.labels.assign(box_n, 0);
    seg.smoothed.assign(box_n, 0.0f);
    std::vector<std::int16_t> enamel;
    for (int k = 0; k < seg.box_dims.z(); ++k)
        for (int j = 0; j < seg.box_dims.y(); ++j)
            for (int i = 0; i < seg.box_dims.x(); ++i) {
                const std::size_t src = static_cast<std::size_t>(seg.box_lo.x() + i) +
                                        static_cast<std::size_t>(volume.dims.x()) *
                                            (static_cast<std::size_t>(seg.box_lo.y() + j) +
                                             static_cast<std::size_t>(volume.dims.y()) *
                                                 static_cast<std::size_t>(seg.box_lo.z() + k));
                const std::size_t dst = seg.index(i, j, k);
                seg.smoothed[dst] = static_cast<float>(volume.voxels[src]);
                const int t = tooth_of[lab[src]];
                if (lab[src] != 0 && t >= 0) {
                    seg.labels[dst] = t + 1;
                    enamel.push_back(volume.voxels[src]);
                }
            }
    const auto mid = enamel.begin() + static_cast<std::ptrdiff_t>(enamel.size() / 2);
    std::nth_element(enamel.begin(), mid, enamel.end());
    seg.median_enamel_hu = *mid;

    if (options.smoothing_sigma_mm > 0.0) {
        auto box = FloatImage::New();
        FloatImage::RegionType region;
        FloatImage::SizeType size;
        FloatImage::SpacingType spacing;
        for (unsigned d = 0; d < 3; ++d) {
            size[d] = static_cast<itk::SizeValueType>(seg.box_dims[static_cast<int>(d)]);
            spacing[d] = volume.spacing[static_cast<int>(d)];
        }
        region.SetSize(size);
        box->SetRegions(region);
        box->SetSpacing(spacing);
        box->Allocate();
        std::copy(seg.smoothed.begin(), seg.smoothed.end(), box->GetBufferPointer());
        // A sampled Gaussian kernel: exact for the sub-voxel sigmas used here, where the recursive
        // (Deriche) approximation is not.
        using Smooth = itk::DiscreteGaussianImageFilter<FloatImage, FloatImage>;
        auto smooth = Smooth::New();
        smooth->SetInput(box);
        smooth->SetUseImageSpacing(true);
        smooth->SetVariance(options.smoothing_sigma_mm * options.smoothing_sigma_mm);
        smooth->SetMaximumError(0.01);
        smooth->SetMaximumKernelWidth(32);
        smooth->Update();
        const float* out = smooth->GetOutput()->GetBufferPointer();
        std::copy(out, out + box_n, seg.smoothed.begin());
    }
    return seg;
}

}  // namespace trident::surface_registration::detail
