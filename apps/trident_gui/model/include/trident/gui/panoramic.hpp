#pragma once
// A dental panoramic reformat of the CBCT, free of Qt: the dental arch is fitted in the axial plane as a
// parabola y(x) through the dense (tooth and cortical bone) voxels, and the volume is sampled on the curved
// surface that stands on it, as a thick slab across the arch (like an orthopantomogram).
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "trident/sdk/volume.hpp"

namespace trident::gui {

struct ArchCurve {
    double a = 0, b = 0, c = 0;  // y = a x^2 + b x + c (LPS, mm)
    double x_min = 0, x_max = 0;
    std::vector<Eigen::Vector2d> points;  // samples along the curve, equally spaced in arc length
    double step_mm = 0.25;
};

// Least-squares parabola through the voxels at or above `threshold_hu` (default: dentine and enamel, so
// the teeth) (nullopt with fewer than 100).
std::optional<ArchCurve> fitArch(const Volume& volume, double threshold_hu = 1800.0, double step_mm = 0.25);

struct Panoramic {
    ArchCurve arch;
    int width = 0, height = 0;  // pixels: along the arch, and down from z_top
    double z_top = 0, pixel_mm = 0.25;
    std::vector<std::int16_t> hu;  // row-major, width x height
    // Pixel position (u along the arch, v down) of a point, with its distance from the curved surface (mm).
    Eigen::Vector3d locate(const Eigen::Vector3d& p_mm) const;
};

// Mean over a slab of `thickness_mm` across the arch.
Panoramic makePanoramic(const Volume& volume, const ArchCurve& arch, double thickness_mm = 6.0);

}  // namespace trident::gui
