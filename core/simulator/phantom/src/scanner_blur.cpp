#include "scanner_blur.hpp"

#include <itkImage.h>
#include <itkImportImageFilter.h>
#include <itkSmoothingRecursiveGaussianImageFilter.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace trident::phantom::detail {

void gaussianBlur(std::vector<std::int16_t>& voxels, const std::array<int, 3>& dims, double voxel_mm, double sigma_mm) {
    using Image = itk::Image<float, 3>;
    std::vector<float> values(voxels.begin(), voxels.end());
    auto import = itk::ImportImageFilter<float, 3>::New();
    itk::ImportImageFilter<float, 3>::SizeType size;
    for (unsigned d = 0; d < 3; ++d) size[d] = static_cast<itk::SizeValueType>(dims[d]);
    itk::ImportImageFilter<float, 3>::RegionType region;
    region.SetSize(size);
    import->SetRegion(region);
    const double spacing[3] = {voxel_mm, voxel_mm, voxel_mm};
    import->SetSpacing(spacing);
    import->SetImportPointer(values.data(), values.size(), false);

    auto smooth = itk::SmoothingRecursiveGaussianImageFilter<Image, Image>::New();
    smooth->SetInput(import->GetOutput());
    smooth->SetSigma(sigma_mm);  // in physical units (mm), as the spacing
    smooth->Update();
    const float* out = smooth->GetOutput()->GetBufferPointer();
    constexpr double lo = std::numeric_limits<std::int16_t>::min(), hi = std::numeric_limits<std::int16_t>::max();
    for (std::size_t i = 0; i < voxels.size(); ++i) {
        voxels[i] = static_cast<std::int16_t>(std::lround(std::clamp(static_cast<double>(out[i]), lo, hi)));
    }
}

}  // namespace trident::phantom::detail
