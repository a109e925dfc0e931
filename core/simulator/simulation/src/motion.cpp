#include "trident/simulation/motion.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace trident::simulation {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

class StaticMotion final : public Motion {
public:
    explicit StaticMotion(const Eigen::Isometry3d& pose) : pose_(pose) {}
    Eigen::Isometry3d poseAt(double) const override { return pose_; }

private:
    Eigen::Isometry3d pose_;
};

class PivotMotion final : public Motion {
public:
    PivotMotion(const Eigen::Vector3d& pivot, const Eigen::Vector3d& tip, const Eigen::Vector3d& up, double cone_deg,
                double period_s)
        : pivot_(pivot), tip_(tip), cone_(cone_deg * kDeg), period_(period_s) {
        // Base rotation: maps the tool's tip->origin direction onto `up`.
        const Eigen::Vector3d shaft = tip_.norm() > 1e-9 ? Eigen::Vector3d(-tip_.normalized()) : Eigen::Vector3d::UnitZ();
        base_ = Eigen::Quaterniond::FromTwoVectors(shaft, up.normalized()).toRotationMatrix();
        up_ = up.normalized();
        perp_ = up_.unitOrthogonal();
    }
    Eigen::Isometry3d poseAt(double t) const override {
        const double phase = 2.0 * std::numbers::pi * t / period_;
        // Tilt by the cone angle about an axis that turns around `up`; the tool also spins slowly.
        const Eigen::Vector3d tilt_axis = Eigen::AngleAxisd(phase, up_) * perp_;
        const Eigen::Matrix3d r = Eigen::AngleAxisd(cone_, tilt_axis).toRotationMatrix() *
                                  Eigen::AngleAxisd(0.25 * std::sin(phase), up_).toRotationMatrix() * base_;
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.linear() = r;
        pose.translation() = pivot_ - r * tip_;  // the tip stays on the pivot
        return pose;
    }

private:
    Eigen::Vector3d pivot_, tip_, up_, perp_;
    Eigen::Matrix3d base_;
    double cone_, period_;
};

class DrillMotion final : public Motion {
public:
    DrillMotion(const Eigen::Vector3d& entry, const Eigen::Vector3d& direction, const Eigen::Vector3d& tip,
                const Eigen::Matrix3d& orientation, double depth, double speed)
        : entry_(entry), dir_(direction.normalized()), tip_(tip), r_(orientation), depth_(depth), speed_(speed) {}
    Eigen::Isometry3d poseAt(double t) const override {
        const double cycle = 2.0 * depth_ / speed_;
        const double u = std::fmod(std::max(t, 0.0), cycle) * speed_;
        const double d = u <= depth_ ? u : 2.0 * depth_ - u;  // down, then back up
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.linear() = r_;
        pose.translation() = entry_ + d * dir_ - r_ * tip_;
        return pose;
    }

private:
    Eigen::Vector3d entry_, dir_, tip_;
    Eigen::Matrix3d r_;
    double depth_, speed_;
};

class WaypointMotion final : public Motion {
public:
    WaypointMotion(std::vector<Eigen::Isometry3d> poses, double hold_s) : poses_(std::move(poses)), hold_(hold_s) {}
    Eigen::Isometry3d poseAt(double t) const override {
        const double k = std::floor(std::max(t, 0.0) / hold_);
        return poses_[k >= static_cast<double>(poses_.size()) ? poses_.size() - 1 : static_cast<std::size_t>(k)];
    }

private:
    std::vector<Eigen::Isometry3d> poses_;
    double hold_;
};

class RandomSmoothMotion final : public Motion {
public:
    RandomSmoothMotion(const Eigen::Vector3d& center, const Eigen::Vector3d& extent, const Eigen::Matrix3d& r,
                       double angle_deg, double speed_hz, std::uint64_t seed)
        : center_(center), extent_(extent), r_(r), angle_(angle_deg * kDeg) {
        std::mt19937_64 rng(seed);
        std::uniform_real_distribution<double> freq(0.3 * speed_hz, 1.0 * speed_hz);
        std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
        for (auto& c : comps_) c = {freq(rng), phase(rng), freq(rng), phase(rng)};
    }
    Eigen::Isometry3d poseAt(double t) const override {
        auto wave = [&](int i) {
            const auto& c = comps_[static_cast<std::size_t>(i)];
            // Two incommensurate sinusoids, scaled to stay within [-1, 1].
            return 0.5 * (std::sin(2 * std::numbers::pi * c[0] * t + c[1]) +
                          std::sin(2 * std::numbers::pi * c[2] * t + c[3]));
        };
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.translation() = center_ + Eigen::Vector3d(extent_.x() * wave(0), extent_.y() * wave(1),
                                                        extent_.z() * wave(2));
        pose.linear() = (Eigen::AngleAxisd(angle_ * wave(3), Eigen::Vector3d::UnitX()) *
                         Eigen::AngleAxisd(angle_ * wave(4), Eigen::Vector3d::UnitY()) *
                         Eigen::AngleAxisd(angle_ * wave(5), Eigen::Vector3d::UnitZ()))
                            .toRotationMatrix() *
                        r_;
        return pose;
    }

private:
    Eigen::Vector3d center_, extent_;
    Eigen::Matrix3d r_;
    double angle_;
    std::array<std::array<double, 4>, 6> comps_{};
};

}  // namespace

Eigen::Matrix3d rotationFromEulerDeg(const Eigen::Vector3d& d) {
    return (Eigen::AngleAxisd(d.z() * kDeg, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(d.y() * kDeg, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(d.x() * kDeg, Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
}

std::unique_ptr<Motion> makeStatic(const Eigen::Isometry3d& pose) { return std::make_unique<StaticMotion>(pose); }

std::unique_ptr<Motion> makePivot(const Eigen::Vector3d& pivot, const Eigen::Vector3d& tip, const Eigen::Vector3d& up,
                                  double cone_deg, double period_s) {
    return std::make_unique<PivotMotion>(pivot, tip, up, cone_deg, period_s);
}

std::unique_ptr<Motion> makeDrill(const Eigen::Vector3d& entry, const Eigen::Vector3d& direction,
                                  const Eigen::Vector3d& tip, const Eigen::Matrix3d& orientation, double depth_mm,
                                  double speed_mm_s) {
    return std::make_unique<DrillMotion>(entry, direction, tip, orientation, depth_mm, speed_mm_s);
}

std::unique_ptr<Motion> makeWaypoints(std::vector<Eigen::Isometry3d> poses, double hold_s) {
    if (poses.empty()) throw std::invalid_argument("waypoint motion: no poses");
    if (!(hold_s > 0.0)) throw std::invalid_argument("waypoint motion: the hold must be positive");
    return std::make_unique<WaypointMotion>(std::move(poses), hold_s);
}

std::unique_ptr<Motion> makeRandomSmooth(const Eigen::Vector3d& center, const Eigen::Vector3d& extent_mm,
                                         const Eigen::Matrix3d& orientation, double angle_deg, double speed_hz,
                                         std::uint64_t seed) {
    return std::make_unique<RandomSmoothMotion>(center, extent_mm, orientation, angle_deg, speed_hz, seed);
}

}  // namespace trident::simulation
