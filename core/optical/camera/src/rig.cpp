#include "trident/camera/rig.hpp"

#include "trident/camera/epipolar.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::camera {

RelativePose relativeToMiddle(const Eigen::Matrix3d& R_c, const Eigen::Vector3d& T_c, const Eigen::Matrix3d& R_m,
                              const Eigen::Vector3d& T_m) {
    // Eq. 5 (left) / eq. 6 (right); R_m^-1 = R_m^T for a rotation.
    const Eigen::Matrix3d R_cm = R_c * R_m.transpose();
    return {R_cm, T_c - R_cm * T_m};
}

const CameraModel* CameraRig::find(std::string_view name) const {
    for (const auto& c : cameras)
        if (c.name() == name) return &c;
    return nullptr;
}

const CameraModel& CameraRig::at(std::string_view name) const {
    if (const auto* c = find(name)) return *c;
    throw Error("camera rig has no camera named '" + std::string(name) + "'");
}

std::optional<std::size_t> CameraRig::indexOf(std::string_view name) const {
    for (std::size_t i = 0; i < cameras.size(); ++i)
        if (cameras[i].name() == name) return i;
    return std::nullopt;
}

Eigen::Matrix3d CameraRig::fundamental(std::string_view a, std::string_view b) const {
    return camera::fundamental(at(a), at(b));
}

CameraRig unifyToMiddle(const CameraRig& rig) {
    const CameraModel& m = rig.at(kMiddle);
    CameraRig out;
    for (const auto& c : rig.cameras) {
        const RelativePose p = relativeToMiddle(c.R(), c.t(), m.R(), m.t());
        out.cameras.emplace_back(c.name(), c.intrinsics(), p.R, p.t);
    }
    return out;
}

}  // namespace trident::camera
