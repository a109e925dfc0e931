#pragma once
// The enamel surface of the teeth, extracted from the pre-operative CBCT, for marker-free trace
// registration (trace.hpp): the surface a calibrated pointer can touch, with a closest-point query.
//
// Method, in the order it runs (ITK for the segmentation, VTK for the surface):
// 1. Enamel mask: voxels at or above `enamel_threshold_hu`, inside the optional ROI. The default,
//    2150 HU, lies midway between dentine (about 1900 HU) and enamel (about 2400 HU): it separates
//    crowns from roots and from cortical bone (about 1500 HU), which a histogram threshold (Otsu)
//    over a jaw volume does not, as air and soft tissue dominate its histogram.
// 2. Teeth: 6-connected components of the mask (itk::ConnectedComponentImageFilter). A component
//    is a tooth when its volume lies within [min_tooth_volume_mm3, max_tooth_volume_mm3]: a
//    radio-opaque bead (1.5 mm: 1.8 mm^3) is too small, a block of metal or bone too large. Every
//    other component is listed in `rejected` with its reason.
// 3. Smoothing: a sampled Gaussian of `smoothing_sigma_mm` (itk::DiscreteGaussianImageFilter)
//    over a box around the teeth (their bounding box plus margins).
// 4. Surface: the iso-surface of the smoothed image (vtkFlyingEdges3D) at `surface_level_hu`,
//    by default the half-maximum between the median HU of the teeth's enamel voxels and `air_hu`.
//    A traced surface borders air, and the half-maximum is where a blurred (partial-volume) edge
//    lies; the enamel threshold would put the surface ~1.5 blur widths inside the tooth. Point
//    normals are the image gradient's direction (outward: towards lower HU).
// 5. Teeth only: a triangle is kept when a voxel of a tooth component lies within
//    `surface_margin_mm` of its centroid (at least one voxel diagonal); it is labelled with that
//    component. The iso-surfaces of beads, the tube and bone away from the teeth are dropped; the
//    crest of the bone right beside a crown stays (it is touchable anatomy too).
// 6. Closest-point queries: a vtkStaticCellLocator over the triangles; the normal at the closest
//    point interpolates the vertex normals (barycentric).
//
// Frames: every point and normal is in the image frame (the volume's LPS patient frame, mm):
// x = origin + direction * diag(spacing) * ijk, as trident::Volume defines it.
//
// Errors, in the order they are checked (trident::ConfigError with "enamel surface" and the
// field): options out of range; an empty volume (no voxels, or dims that do not match the voxel
// count, or a non-positive spacing); no voxel at or above the enamel threshold ("no enamel");
// no component of tooth size; an empty iso-surface.
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "trident/sdk/volume.hpp"

namespace trident::surface_registration {

// An axis-aligned box in the image (LPS) frame, mm.
struct Box {
    Eigen::Vector3d lo = Eigen::Vector3d::Zero();
    Eigen::Vector3d hi = Eigen::Vector3d::Zero();
};

struct EnamelSurfaceOptions {
    double enamel_threshold_hu = 2150.0;  // segmentation (see 1.)
    // Iso-level of the surface; NaN: midway between the teeth's median enamel HU and air_hu.
    double surface_level_hu = std::numeric_limits<double>::quiet_NaN();
    double air_hu = -1000.0;
    double smoothing_sigma_mm = 0.25;     // Gaussian standard deviation; 0 disables
    double min_tooth_volume_mm3 = 20.0;   // thresholded volume of a component counted as a tooth
    double max_tooth_volume_mm3 = 2000.0;
    double surface_margin_mm = 0.6;       // triangles this close to a tooth component are kept
    std::optional<Box> roi;               // only voxels inside take part (image frame, mm)
};

// A tooth (a kept component of the enamel mask).
struct ToothComponent {
    int index = 0;                     // 0-based, by decreasing volume
    double volume_mm3 = 0.0;           // thresholded enamel volume
    Eigen::Vector3d centroid_mm = Eigen::Vector3d::Zero();  // image frame
    int triangles = 0;                 // surface triangles labelled with this component
};

struct ClosestPoint {
    Eigen::Vector3d point = Eigen::Vector3d::Zero();   // on the surface, image frame
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, outward
    double distance_mm = 0.0;
    int component = -1;                // ToothComponent::index of the triangle
};

// The extracted surface. Copies share the (immutable) mesh and locator; closest() is safe to call
// from several threads at once.
class EnamelSurface {
public:
    EnamelSurface();
    ~EnamelSurface();
    EnamelSurface(const EnamelSurface&);
    EnamelSurface& operator=(const EnamelSurface&);
    EnamelSurface(EnamelSurface&&) noexcept;
    EnamelSurface& operator=(EnamelSurface&&) noexcept;

    // Mesh vertices and their unit outward normals (image frame, mm), and triangles (vertex indices).
    const std::vector<Eigen::Vector3d>& points() const;
    const std::vector<Eigen::Vector3d>& normals() const;
    const std::vector<Eigen::Vector3i>& triangles() const;
    const std::vector<int>& triangleComponents() const;  // ToothComponent::index per triangle

    int teeth() const;                                  // number of tooth components
    const std::vector<ToothComponent>& components() const;
    const std::vector<std::string>& rejected() const;   // "component at (x, y, z) mm: 1.8 mm^3, too small ..."
    double thresholdHu() const;                         // the enamel threshold used
    double surfaceLevelHu() const;                      // the iso-level used
    double extractionSeconds() const;                   // wall time of extractEnamelSurface

    // The point of the surface nearest to `p` (image frame). Never fails on a non-empty surface.
    ClosestPoint closest(const Eigen::Vector3d& p) const;

    struct Impl;

private:
    friend EnamelSurface extractEnamelSurface(const trident::Volume&, const EnamelSurfaceOptions&);
    std::shared_ptr<const Impl> impl_;
};

EnamelSurface extractEnamelSurface(const trident::Volume& volume, const EnamelSurfaceOptions& options = {});

}  // namespace trident::surface_registration
