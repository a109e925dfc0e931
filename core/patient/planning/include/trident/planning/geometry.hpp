#pragma once
// Distances between the implant (a finite, flat-ended cylinder) and tubes around polylines.
#include <Eigen/Core>
#include <vector>

namespace trident::planning {

struct Cylinder {
    Eigen::Vector3d top = Eigen::Vector3d::Zero();     // centre of the entry (platform) face
    Eigen::Vector3d bottom = Eigen::Vector3d::Zero();  // centre of the apex face
    double radius = 0.0;
};

// Signed distance from a point to the cylinder surface: positive outside, negative inside
// (minus the depth to the nearest face). Convex in the point.
double signedDistance(const Cylinder& c, const Eigen::Vector3d& p);

// Smallest signed distance from the cylinder to any point of the segment [a, b], found by golden-
// section search (exact up to 1e-9 mm because the signed distance is convex along a line);
// `closest` receives the point of the segment where it is reached.
double segmentDistance(const Cylinder& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       Eigen::Vector3d* closest = nullptr);

// Surface-to-surface distance from the cylinder to the tube of radius `tube_radius` around a
// polyline (a single point is a sphere): min over the polyline of signedDistance - tube_radius.
// Negative values mean the two overlap. +infinity for an empty polyline.
double tubeDistance(const Cylinder& c, const std::vector<Eigen::Vector3d>& polyline, double tube_radius,
                    Eigen::Vector3d* closest = nullptr);

// Two unit vectors completing `axis` (unit) to a right-handed orthonormal basis.
void perpendicularBasis(const Eigen::Vector3d& axis, Eigen::Vector3d& e1, Eigen::Vector3d& e2);

}  // namespace trident::planning
