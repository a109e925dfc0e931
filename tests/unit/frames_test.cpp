#include <gtest/gtest.h>

#include "trident/sdk/frames.hpp"

using trident::FramedPoint;
using trident::FrameMismatchError;
using trident::RigidTransform;

namespace {
Eigen::Isometry3d pose(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    m.translation() = t;
    return m;
}
}  // namespace

TEST(RigidTransform, ComposesWhenFramesChain) {
    const RigidTransform tool_to_ref("tool", "reference", pose(0.3, {1, 2, 3}, {10, 0, 5}));
    const RigidTransform ref_to_image("reference", "image", pose(-1.1, {0, 1, 0}, {-4, 7, 100}));
    const RigidTransform tool_to_image = ref_to_image * tool_to_ref;
    EXPECT_EQ(tool_to_image.from(), "tool");
    EXPECT_EQ(tool_to_image.to(), "image");
    const Eigen::Vector3d p(1.5, -2.0, 30.0);
    const Eigen::Vector3d expected = ref_to_image.matrix() * (tool_to_ref.matrix() * p);
    EXPECT_LT((tool_to_image.applyToPoint(p) - expected).norm(), 1e-12);
}

TEST(RigidTransform, RefusesCompositionOfMismatchedFrames) {
    const RigidTransform tool_to_tracker("tool", "tracker");
    const RigidTransform ref_to_image("reference", "image");
    try {
        (void)(ref_to_image * tool_to_tracker);
        FAIL() << "expected FrameMismatchError";
    } catch (const FrameMismatchError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("reference->image"), std::string::npos) << what;
        EXPECT_NE(what.find("tool->tracker"), std::string::npos) << what;
    }
}

TEST(RigidTransform, RefusesPointInWrongFrame) {
    const RigidTransform t("tool", "tracker");
    EXPECT_THROW((void)(t * FramedPoint{"image", {0, 0, 0}}), FrameMismatchError);
    const FramedPoint p = t * FramedPoint{"tool", {1, 2, 3}};
    EXPECT_EQ(p.frame, "tracker");
}

TEST(RigidTransform, InverseSwapsFramesAndUndoes) {
    const RigidTransform t("tool", "tracker", pose(2.0, {0.2, -1, 0.4}, {3, 4, 900}));
    const RigidTransform inv = t.inverse();
    EXPECT_EQ(inv.from(), "tracker");
    EXPECT_EQ(inv.to(), "tool");
    const RigidTransform id = inv * t;
    EXPECT_LT((id.matrix().matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
    EXPECT_THROW((void)(t * t), FrameMismatchError);
}
