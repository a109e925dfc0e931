#pragma once
// Point transfer into a third view: triangulate a two-view correspondence and project it into the
// third camera. On a collinear rig the third view's two epipolar lines coincide (eq. 8 gives no
// unique intersection), so trinocular matching predicts the third point this way instead.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "trident/triangulation/triangulate.hpp"

namespace trident::triangulation {

struct TransferredPoint {
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  // triangulated from the pair (world, mm)
    Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // predicted distorted pixel in the third view
    double pair_rms_px = 0.0;                         // reprojection RMS of the pair
    bool in_image = false;                            // pixel inside the third image
};

// nullopt if the pair does not triangulate (see TriangulationStatus), the third index is out of
// range or the point is not in front of the third camera.
std::optional<TransferredPoint> transferToThirdView(const std::vector<camera::CameraModel>& cameras,
                                                    const Observation& a, const Observation& b, std::size_t third,
                                                    const TriangulationOptions& options = {});

}  // namespace trident::triangulation
