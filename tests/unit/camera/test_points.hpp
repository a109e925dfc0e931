#pragma once
// Shared helpers for the camera and triangulation tests.
#include <Eigen/Geometry>
#include <random>
#include <vector>

namespace trident::test {

// Uniform random points in the paper's working volume (middle camera frame, mm):
// x in +-400, y in +-200, z in 540..1380.
inline std::vector<Eigen::Vector3d> workingVolumePoints(int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(-400, 400), uy(-200, 200), uz(540, 1380);
    std::vector<Eigen::Vector3d> out;
    for (int i = 0; i < n; ++i) out.emplace_back(ux(rng), uy(rng), uz(rng));
    return out;
}

inline Eigen::Matrix3d randomRotation(std::mt19937& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

}  // namespace trident::test
