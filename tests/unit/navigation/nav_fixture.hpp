#pragma once
// A navigator on a vertical planned axis with the reference template at a known pose.
#include <Eigen/Geometry>

#include "trident/navigation/navigator.hpp"

namespace trident::navigation::test {

inline InstrumentModel drill() {
    InstrumentModel m;
    m.name = "hp";
    m.tool = "handpiece";
    m.tip_mm = {0, 0, 100};  // tip 100 mm along the tool's z axis
    m.axis = Eigen::Vector3d::UnitZ();
    m.drill_model_to_tool = RigidTransform(frames::kDrillModel, "handpiece");
    return m;
}

// Image frame = reference frame shifted by (10, 20, 30).
inline RigidTransform registration() {
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.translation() = Eigen::Vector3d(10, 20, 30);
    return {frames::kReference, frames::kImage, m};
}

inline PlannedAxis plan() { return {{10, 20, 30}, {10, 20, 40}}; }  // 10 mm along +z of the image

inline Eigen::Isometry3d referencePose() {
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    m.translation() = Eigen::Vector3d(5, -40, 900);
    return m;
}

// A frame where the drill tip sits at `tip_ref` (reference frame) with its axis along `axis_ref`.
inline TrackingFrame frameWithTip(const Eigen::Vector3d& tip_ref, const Eigen::Vector3d& axis_ref,
                                  const Eigen::Isometry3d& ref_pose = referencePose(),
                                  ToolStatus instrument = ToolStatus::OK, ToolStatus reference = ToolStatus::OK) {
    // tool pose in the reference frame: z axis -> axis_ref, origin so that origin + 100 * axis = tip
    Eigen::Isometry3d tool_in_ref = Eigen::Isometry3d::Identity();
    tool_in_ref.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis_ref.normalized()).toRotationMatrix();
    tool_in_ref.translation() = tip_ref - 100.0 * axis_ref.normalized();
    TrackingFrame f;
    f.timestamp.time = SteadyClock::time_point(std::chrono::seconds(1000));
    f.timestamp.frame_index = 7;
    f.cameras = {{"left", CameraStatus::OK}, {"middle", CameraStatus::OK}, {"right", CameraStatus::OK}};
    ToolPose hp{"handpiece", instrument, RigidTransform("handpiece", frames::kTracker, ref_pose * tool_in_ref), 0.01,
                {"left", "middle", "right"}, 3};
    ToolPose ref{"reference", reference, RigidTransform("reference", frames::kTracker, ref_pose), 0.01,
                 {"left", "middle", "right"}, 4};
    f.tools = {hp, ref};
    return f;
}

}  // namespace trident::navigation::test
