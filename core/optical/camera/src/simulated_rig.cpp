#include "trident/camera/simulated_rig.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

namespace trident::camera {

Intrinsics simulatedIntrinsics(const RigSpec& s) {
    if (!(s.width_px > 0 && s.height_px > 0 && s.pixel_pitch_mm > 0.0 && s.focal_mm > 0.0)) {
        throw std::invalid_argument("RigSpec: image size, pixel pitch and focal length must be positive");
    }
    Intrinsics in;
    const double f = s.focal_mm / s.pixel_pitch_mm;
    in.K << f, 0.0, (s.width_px - 1) / 2.0, 0.0, f, (s.height_px - 1) / 2.0, 0.0, 0.0, 1.0;
    in.dist = s.dist;
    in.width = s.width_px;
    in.height = s.height_px;
    return in;
}

CameraModel makeLookAtCamera(std::string name, const Intrinsics& intrinsics, const Eigen::Vector3d& center,
                             const Eigen::Vector3d& target) {
    const Eigen::Vector3d z = (target - center).normalized();
    const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z);  // horizontal, to the right
    if (!(x.norm() > 1e-9)) throw std::invalid_argument("makeLookAtCamera: viewing direction parallel to world y");
    Eigen::Matrix3d R;  // rows: the camera axes in world coordinates
    R.row(0) = x.normalized().transpose();
    R.row(2) = z.transpose();
    R.row(1) = z.cross(x.normalized()).transpose();
    return {std::move(name), intrinsics, R, -R * center};
}

CameraRig makeSimulatedRig(const RigSpec& s) {
    if (!(s.baseline_mm > 0.0 && s.verge_distance_mm > 0.0 && std::isfinite(s.middle_rise_mm))) {
        throw std::invalid_argument("RigSpec: baseline and verge distance must be positive");
    }
    const Intrinsics in = simulatedIntrinsics(s);
    const Eigen::Vector3d target(0.0, 0.0, s.verge_distance_mm);
    // y is down: a middle camera raised above the bar puts the bar below it (+y).
    const double bar_y = s.triangular ? s.middle_rise_mm : 0.0;
    CameraRig rig;
    rig.cameras.push_back(makeLookAtCamera(std::string(kLeft), in, {-s.baseline_mm, bar_y, 0.0}, target));
    rig.cameras.emplace_back(std::string(kMiddle), in, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    rig.cameras.push_back(makeLookAtCamera(std::string(kRight), in, {s.baseline_mm, bar_y, 0.0}, target));
    return rig;
}

}  // namespace trident::camera
