#pragma once
// Seeded pivot recordings with known truth, for tests and benches: a tool with its tip in a pit,
// its shaft tilted within a cone about `up` and spun about the shaft, measured with Gaussian pose
// noise and a fraction of outlier poses.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace trident::instrument_calibration {

struct PivotSimulation {
    Eigen::Vector3d tip_mm = Eigen::Vector3d(-8.0, 5.0, -160.0);   // true tip, tool frame (non-zero)
    Eigen::Vector3d pivot_mm = Eigen::Vector3d(30.0, -40.0, 900.0);  // true pit, world frame
    Eigen::Vector3d up = Eigen::Vector3d(0.0, 0.0, -1.0);  // world: mean direction from the pit to the tool origin
    double spread_deg = 30.0;  // shaft tilt from `up`: uniform over the spherical cap of this half-angle
    double spin_deg = 20.0;    // rotation about the shaft: uniform in +-spin_deg
    std::size_t poses = 200;
    double noise_position_mm = 0.02;  // per-axis sigma of the measured translation
    double noise_rotation_deg = 0.01;  // sigma of the angle of a rotation about a random axis
    // Outliers: this fraction of the poses (rounded, at random positions) gets a gross error, a
    // translation of uniform length in [outlier_min_mm, outlier_max_mm] in a random direction and
    // a rotation of uniform angle in [0, outlier_rotation_deg] about a random axis.
    double outlier_fraction = 0.0;
    double outlier_min_mm = 2.0;
    double outlier_max_mm = 10.0;
    double outlier_rotation_deg = 5.0;
    // Marker output: tool-frame markers mapped by the measured pose, plus per-axis noise.
    std::vector<Eigen::Vector3d> markers = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(50, 0, 0),
                                            Eigen::Vector3d(0, 70, 0), Eigen::Vector3d(-30, -40, 10)};
    double marker_noise_mm = 0.0;
    std::uint64_t seed = 1;
};

struct SimulatedPivot {
    std::vector<Eigen::Isometry3d> truth;     // tool -> world, exact: truth_i * tip = pivot
    std::vector<Eigen::Isometry3d> poses;     // measured
    std::vector<bool> outlier;                // per pose
    std::vector<std::vector<Eigen::Vector3d>> marker_frames;  // measured marker positions (world)
};

// Deterministic in the settings (including the seed).
SimulatedPivot simulatePivot(const PivotSimulation& settings);

}  // namespace trident::instrument_calibration
