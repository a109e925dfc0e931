#pragma once
// Triangulation of one point from two or more calibrated views.
// Linear multi-view DLT on ideal (undistorted) pixels, conditioned by working in normalised camera
// coordinates and a scaled world frame, then Gauss-Newton on the reprojection error in DISTORTED
// pixels (what the detector measures) with the analytic Jacobian of CameraModel::project.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trident/camera/camera_model.hpp"
#include "trident/camera/rig.hpp"

namespace trident::triangulation {

// One detection: an index into the camera list and the detected (distorted) pixel.
struct Observation {
    std::size_t camera = 0;
    Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

struct TriangulationOptions {
    double sigma_px = 0.1;             // centroid noise (1 sigma per coordinate) for the covariance
    int max_iterations = 20;           // Gauss-Newton iterations
    double step_tolerance_mm = 1e-9;   // converged when the update is smaller
    double min_depth_mm = 1.0;         // a point must be at least this far in front of every view
    double min_conditioning = 1e-10;   // smallest/largest singular value below this: degenerate
};

enum class TriangulationStatus {
    OK,
    TOO_FEW_VIEWS,   // fewer than 2 observations
    INVALID_INPUT,   // camera index out of range, camera observed twice, non-finite pixel
    BEHIND_CAMERA,   // the solution is not in front of every camera used
    DEGENERATE,      // rays (nearly) coincide, e.g. a single optical centre: depth undetermined
    NOT_CONVERGED,   // Gauss-Newton did not converge; point holds the last estimate
};
std::string_view toString(TriangulationStatus s);

struct ViewResidual {
    std::size_t camera = 0;
    Eigen::Vector2d residual_px = Eigen::Vector2d::Zero();  // observed - reprojected, distorted pixels
};

struct TriangulatedPoint {
    TriangulationStatus status = TriangulationStatus::INVALID_INPUT;
    std::string message;  // why, when not OK
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  // world (mm)
    double rms_px = 0.0;  // sqrt(sum |residual|^2 / views)
    std::vector<ViewResidual> residuals;  // one per observation, in input order
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // sigma^2 (J^T J)^-1, mm^2
    bool converged = false;
    int iterations = 0;

    bool ok() const { return status == TriangulationStatus::OK; }
};

// The linear (DLT) estimate alone; nullopt when the views are degenerate or the input invalid.
std::optional<Eigen::Vector3d> triangulateLinear(const std::vector<camera::CameraModel>& cameras,
                                                 const std::vector<Observation>& observations);

TriangulatedPoint triangulate(const std::vector<camera::CameraModel>& cameras,
                              const std::vector<Observation>& observations, const TriangulationOptions& options = {});
inline TriangulatedPoint triangulate(const camera::CameraRig& rig, const std::vector<Observation>& observations,
                                     const TriangulationOptions& options = {}) {
    return triangulate(rig.cameras, observations, options);
}

}  // namespace trident::triangulation
