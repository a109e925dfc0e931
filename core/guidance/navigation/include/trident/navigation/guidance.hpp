#pragma once
// Guidance values of one frame (paper section 2.4, BRIEF section 2.7): the drill tip and axis in the
// image frame against the planned implant axis (entry -> apex).
#include <Eigen/Geometry>
#include <vector>

namespace trident::navigation {

struct PlannedAxis {
    Eigen::Vector3d entry_mm = Eigen::Vector3d::Zero();  // image frame
    Eigen::Vector3d apex_mm = Eigen::Vector3d::Zero();
    Eigen::Vector3d direction() const { return (apex_mm - entry_mm).normalized(); }
    double length() const { return (apex_mm - entry_mm).norm(); }
};

struct GuidanceValues {
    Eigen::Vector3d tip_mm = Eigen::Vector3d::Zero();   // image frame
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();    // image frame, unit, towards the tip
    double entry_distance_mm = 0.0;  // 3D distance from the tip to the planned entry
    double lateral_mm = 0.0;         // distance from the tip to the planned axis line
    double angle_deg = 0.0;          // between the drill axis and the planned axis
    double depth_mm = 0.0;           // tip along the planned axis from the entry (+ towards the apex)
    double depth_to_apex_mm = 0.0;   // planned length - depth (negative: past the apex)
};

// Pure geometry; `axis` need not be unit.
GuidanceValues computeGuidance(const Eigen::Vector3d& tip_mm, const Eigen::Vector3d& axis, const PlannedAxis& plan);

// Shortest distance from a point to a polyline (the nerve canal centreline); infinity when empty.
double distanceToPolyline(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& polyline);
// Shortest distance between segment [a, b] and the polyline.
double segmentToPolylineDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const std::vector<Eigen::Vector3d>& polyline);

}  // namespace trident::navigation
