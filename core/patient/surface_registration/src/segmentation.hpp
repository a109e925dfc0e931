#pragma once
// The ITK half of the enamel surface extraction (steps 1-3 of enamel_surface.hpp), kept in one
// translation unit: plain buffers out, no ITK types.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "trident/sdk/volume.hpp"
#include "trident/surface_registration/enamel_surface.hpp"

namespace trident::surface_registration::detail {

struct Segmentation {
    // The processing box in voxel indices of the volume: [box_lo, box_lo + box_dims).
    Eigen::Vector3i box_lo = Eigen::Vector3i::Zero();
    Eigen::Vector3i box_dims = Eigen::Vector3i::Zero();
    std::vector<float> smoothed;  // over the box, i fastest (HU)
    std::vector<int> labels;      // over the box: tooth index + 1, 0 elsewhere
    std::vector<ToothComponent> teeth;  // triangles not yet counted
    std::vector<std::string> rejected;
    double median_enamel_hu = 0.0;

    std::size_t index(int i, int j, int k) const {
        return static_cast<std::size_t>(i) +
               static_cast<std::size_t>(box_dims.x()) *
                   (static_cast<std::size_t>(j) + static_cast<std::size_t>(box_dims.y()) * static_cast<std::size_t>(k));
    }
};

// Checks the volume and the options, thresholds, labels, keeps the teeth and smooths the box
// around them (margin_voxels beyond their bounding box on every side, clipped to the volume).
Segmentation segmentEnamel(const trident::Volume& volume, const EnamelSurfaceOptions& options, int margin_voxels);

}  // namespace trident::surface_registration::detail
