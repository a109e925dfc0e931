#pragma once
// Scripted rigid motions of a tool (tool -> tracker), a function of time, for the simulator.
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

namespace trident::simulation {

class Motion {
public:
    virtual ~Motion() = default;
    virtual Eigen::Isometry3d poseAt(double t_s) const = 0;
};

// Rotation from Euler angles in degrees, applied X then Y then Z (R = Rz * Ry * Rx).
Eigen::Matrix3d rotationFromEulerDeg(const Eigen::Vector3d& xyz_deg);

// Holds one pose.
std::unique_ptr<Motion> makeStatic(const Eigen::Isometry3d& pose);

// Pivots about `pivot` (tracker frame) with the tool's `tip` (tool frame) fixed on it: the tool axis
// (tip -> tool origin) sweeps a cone of half-angle `cone_deg` about `up` once per `period_s`.
std::unique_ptr<Motion> makePivot(const Eigen::Vector3d& pivot, const Eigen::Vector3d& tip,
                                  const Eigen::Vector3d& up, double cone_deg, double period_s);

// Drills along `direction` from `entry` (tracker frame): the tip goes down `depth_mm` at `speed_mm_s`
// and back up, repeatedly; the tool is oriented by `orientation` (tool -> tracker rotation).
std::unique_ptr<Motion> makeDrill(const Eigen::Vector3d& entry, const Eigen::Vector3d& direction,
                                  const Eigen::Vector3d& tip, const Eigen::Matrix3d& orientation, double depth_mm,
                                  double speed_mm_s);

// Holds each of `poses` for `hold_s` in turn, then the last one (a pointer stepped over traced points).
// Throws std::invalid_argument for no poses or a hold that is not positive.
std::unique_ptr<Motion> makeWaypoints(std::vector<Eigen::Isometry3d> poses, double hold_s);

// A smooth random path: sums of sinusoids with seeded frequencies and phases, position within
// `center` +/- `extent_mm` and orientation within +/- `angle_deg` about `orientation`.
std::unique_ptr<Motion> makeRandomSmooth(const Eigen::Vector3d& center, const Eigen::Vector3d& extent_mm,
                                         const Eigen::Matrix3d& orientation, double angle_deg, double speed_hz,
                                         std::uint64_t seed);

}  // namespace trident::simulation
