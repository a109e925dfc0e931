#pragma once
// The trinocular rig: cameras named "left", "middle", "right" whose extrinsics share one world
// frame, the middle camera's (R = I, t = 0; paper section 2.1.1, eqs. 1-6).
#include <Eigen/Core>
#include <optional>
#include <string_view>
#include <vector>

#include "trident/camera/camera_model.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::camera {

inline constexpr std::string_view kLeft = "left";
inline constexpr std::string_view kMiddle = "middle";
inline constexpr std::string_view kRight = "right";

// x_a = R * x_b + t.
struct RelativePose {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

// Paper eqs. 4-6: from the extrinsics of camera c (R_c, T_c) and of the middle camera (R_m, T_m),
// both w.r.t. a common frame (e.g. the calibration board), the pose of c relative to the middle
// camera: R_cm = R_c R_m^-1, T_cm = T_c - R_c R_m^-1 T_m, so that x_c = R_cm x_m + T_cm.
RelativePose relativeToMiddle(const Eigen::Matrix3d& R_c, const Eigen::Vector3d& T_c, const Eigen::Matrix3d& R_m,
                              const Eigen::Vector3d& T_m);

struct CameraRig {
    std::vector<CameraModel> cameras;  // in file order; the simulated rig gives left, middle, right

    const CameraModel* find(std::string_view name) const;
    const CameraModel& at(std::string_view name) const;  // throws trident::Error if absent
    std::optional<std::size_t> indexOf(std::string_view name) const;

    // F with x_b^T F x_a = 0 for ideal pixels of camera a and b (epipolar.hpp); throws if absent.
    Eigen::Matrix3d fundamental(std::string_view a, std::string_view b) const;
    // The paper's F_lm, F_mr, F_lr (eqs. 7-8): l_m = F_lm x_l, l_r = F_mr x_m, l_r = F_lr x_l.
    Eigen::Matrix3d Flm() const { return fundamental(kLeft, kMiddle); }
    Eigen::Matrix3d Fmr() const { return fundamental(kMiddle, kRight); }
    Eigen::Matrix3d Flr() const { return fundamental(kLeft, kRight); }
};

// Re-expresses a rig whose extrinsics refer to any common frame in the middle camera's frame
// (eqs. 5-6 applied to every camera); the middle camera becomes R = I, t = 0. Throws if no middle.
CameraRig unifyToMiddle(const CameraRig& rig);

}  // namespace trident::camera
