#pragma once
// Finding the implant in the post-operative CBCT near its planned position, and fitting its axis,
// platform centre (entry) and apex with sub-voxel precision.
//
// Method
// 1. Segmentation: voxels at or above metal_hu (titanium is well above bone and enamel) within
//    search_radius_mm of the planned segment (entry -> apex, in post-op coordinates); 26-connected
//    components; the component whose centroid is nearest the planned segment, among those of at
//    least min_voxels voxels.
// 2. Axis, first estimate: PCA of the component's voxel positions weighted by (HU - metal_hu + 1),
//    oriented like the plan (entry -> apex).
// 3. Axis, refined: at stations every 1 mm along the axis (1 mm clear of the ends), rays in 16
//    directions across the axis; along each ray the half-maximum crossing between the level inside
//    (on the axis) and outside (1 .. 2 mm beyond the known radius), linearly interpolated. The
//    first harmonic of the crossing radii gives each station's centre offset; the axis is the line
//    fitted to the station centres (deviation::fitLine). Done twice.
// 4. Ends: the profile along the refined axis (mean over the axis and 6 points at half the radius,
//    trilinear, every profile_step_mm); from the plateau (median over the implant's middle) outward
//    to the half-maximum towards each end's outside level (2 .. 4 mm beyond it), linearly
//    interpolated. The platform centre is the end nearer the planned entry.
// fit_rms_mm is the RMS of (crossing radius - known radius) over all rays of the last pass: how
// well a cylinder of the planned diameter explains the surface.
//
// Refusals (EvaluationRefused): INVALID_INPUT (empty volume, no diameter in the spec, coincident
// planned entry and apex); IMPLANT_NOT_FOUND (no component of min_voxels within the search radius);
// NOT_AN_IMPLANT (measured length off the implant's by more than length_tolerance_mm, or diameter
// by more than diameter_tolerance_mm). The implant's length is spec.length_mm, or the planned
// entry-apex distance when the spec has none.
#include <Eigen/Core>

#include "trident/sdk/planner.hpp"
#include "trident/sdk/volume.hpp"

namespace trident::postop_evaluation {

struct ImplantOptions {
    double metal_hu = 2500.0;
    double search_radius_mm = 6.0;
    int min_voxels = 20;
    double length_tolerance_mm = 1.5;
    double diameter_tolerance_mm = 0.8;
    double profile_step_mm = 0.05;
};

struct FoundImplant {
    Eigen::Vector3d entry_mm = Eigen::Vector3d::Zero();  // platform centre, post-op frame
    Eigen::Vector3d apex_mm = Eigen::Vector3d::Zero();   // post-op frame
    double length_mm = 0.0;        // |apex - entry|
    double diameter_mm = 0.0;      // 2 x mean crossing radius
    int voxels = 0;                // in the segmented component
    double fit_rms_mm = 0.0;       // radial residual against the known radius
    double distance_to_plan_mm = 0.0;  // component centroid to the planned segment
};

// planned_entry_mm / planned_apex_mm: the plan mapped into the post-op frame.
FoundImplant findImplant(const Volume& postop, const Eigen::Vector3d& planned_entry_mm,
                         const Eigen::Vector3d& planned_apex_mm, const ImplantSpec& spec,
                         const ImplantOptions& options = {});

}  // namespace trident::postop_evaluation
