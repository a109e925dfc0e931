#pragma once
// Named coordinate frames and rigid transforms whose frames are checked on composition.
#include <Eigen/Geometry>
#include <string>
#include <utility>

#include "trident/sdk/errors.hpp"

namespace trident {

// Well-known frame names. Tools use their own name as frame name.
namespace frames {
inline constexpr const char* kTracker = "tracker";      // world = middle camera (paper eqs. 1-6)
inline constexpr const char* kReference = "reference";  // reference template on the jaw
inline constexpr const char* kImage = "image";          // CBCT patient frame (LPS, mm)
inline constexpr const char* kDrillModel = "drill_model";
}  // namespace frames

// A point with the frame it is expressed in.
struct FramedPoint {
    std::string frame;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

// Maps coordinates in frame `from()` to frame `to()`: x_to = T * x_from (mm).
class RigidTransform {
public:
    RigidTransform() = default;
    RigidTransform(std::string from, std::string to,
                   const Eigen::Isometry3d& m = Eigen::Isometry3d::Identity())
        : from_(std::move(from)), to_(std::move(to)), m_(m) {}

    static RigidTransform identity(const std::string& frame) { return {frame, frame}; }

    const std::string& from() const noexcept { return from_; }
    const std::string& to() const noexcept { return to_; }
    const Eigen::Isometry3d& matrix() const noexcept { return m_; }
    Eigen::Matrix3d rotation() const { return m_.linear(); }
    Eigen::Vector3d translation() const { return m_.translation(); }

    // (A->B) * (B->C) is a mismatch; (B->C) * (A->B) gives A->C.
    RigidTransform operator*(const RigidTransform& rhs) const {
        if (from_ != rhs.to_) {
            throw FrameMismatchError("cannot compose " + describe() + " after " + rhs.describe() +
                                     ": '" + rhs.to_ + "' is not '" + from_ + "'");
        }
        return {rhs.from_, to_, m_ * rhs.m_};
    }

    FramedPoint operator*(const FramedPoint& x) const {
        if (x.frame != from_) {
            throw FrameMismatchError("cannot apply " + describe() + " to a point in '" + x.frame + "'");
        }
        return {to_, m_ * x.p};
    }

    // Applies to a direction vector expressed in from().
    Eigen::Vector3d applyToVector(const Eigen::Vector3d& v) const { return m_.linear() * v; }
    Eigen::Vector3d applyToPoint(const Eigen::Vector3d& p) const { return m_ * p; }

    RigidTransform inverse() const { return {to_, from_, m_.inverse(Eigen::Isometry)}; }

    std::string describe() const { return from_ + "->" + to_; }

private:
    std::string from_;
    std::string to_;
    Eigen::Isometry3d m_ = Eigen::Isometry3d::Identity();
};

}  // namespace trident
