#pragma once
// Pinhole intrinsics with Brown-Conrady lens distortion: OpenCV's model, formulas and parameter
// order (k1, k2, p1, p2, k3).
//
// Pixel convention (OpenCV's): (u, v) = (column, row); integer values are pixel centres, (0, 0)
// is the centre of the top-left pixel, so a w x h image spans [-0.5, w - 0.5] x [-0.5, h - 0.5]
// and its centre is ((w - 1) / 2, (h - 1) / 2).
//
// "Normalised" coordinates are x' = X/Z, y' = Y/Z in the camera frame (undistorted); "distorted
// normalised" are (x'', y'') after the lens model; pixels are K * (x'', y'', 1).
#include <Eigen/Core>
#include <array>

namespace trident::camera {

using Distortion = std::array<double, 5>;  // k1, k2, p1, p2, k3

struct Intrinsics {
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // [fx s cx; 0 fy cy; 0 0 1], pixels
    Distortion dist{};                                 // k1, k2, p1, p2, k3
    int width = 0;                                     // image size, pixels
    int height = 0;
};

// (x', y') -> (x'', y''):
//   r2 = x'^2 + y'^2, radial = 1 + k1 r2 + k2 r2^2 + k3 r2^3
//   x'' = x' radial + 2 p1 x' y' + p2 (r2 + 2 x'^2)
//   y'' = y' radial + p1 (r2 + 2 y'^2) + 2 p2 x' y'
// `jacobian`, if given, receives d(x'', y'') / d(x', y').
Eigen::Vector2d distortNormalized(const Distortion& dist, const Eigen::Vector2d& undistorted,
                                  Eigen::Matrix2d* jacobian = nullptr);

// Inverse of distortNormalized by Newton's method (|residual| < 1e-14 in normalised units, i.e.
// far below 1e-6 px, anywhere the lens model is invertible). `converged`, if given, tells whether
// the tolerance was reached; the best estimate is returned either way.
Eigen::Vector2d undistortNormalized(const Distortion& dist, const Eigen::Vector2d& distorted,
                                    bool* converged = nullptr);

// Pixel <-> normalised coordinates through K (skew supported).
Eigen::Vector2d pixelToNormalized(const Eigen::Matrix3d& K, const Eigen::Vector2d& pixel);
Eigen::Vector2d normalizedToPixel(const Eigen::Matrix3d& K, const Eigen::Vector2d& normalized);

}  // namespace trident::camera
