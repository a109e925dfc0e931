#include "trident/image_simulation/wand_renderer.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include "trident/sdk/errors.hpp"

namespace trident::image_simulation {

ToolDefinition wandTool(const std::vector<double>& led_offsets_mm, const std::string& name) {
    ToolDefinition t;
    t.name = name;
    for (double s : led_offsets_mm) t.markers.emplace_back(s, 0.0, 0.0);
    return t;
}

std::vector<Eigen::Isometry3d> wandPosesForCalibration(const camera::CameraRig& rig,
                                                       const std::vector<double>& offsets, int n, std::uint64_t seed,
                                                       const WandSpreadSpec& spread) {
    if (n < 1) throw Error("wandPosesForCalibration: need at least one pose");
    if (offsets.size() < 2) throw Error("wandPosesForCalibration: a wand needs at least 2 LEDs");
    std::seed_seq seq{seed, std::uint64_t{0x3a4d}, std::uint64_t{0xca1b}};
    std::mt19937_64 rng(seq);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const double centre = 0.5 * (offsets.front() + offsets.back());
    const camera::CameraModel& ref = rig.find(camera::kMiddle) ? rig.at(camera::kMiddle) : rig.cameras.at(0);
    const double half_w = 0.5 * ref.intrinsics().width / ref.K()(0, 0);
    const double half_h = 0.5 * ref.intrinsics().height / ref.K()(1, 1);
    const double max_tilt = spread.max_out_of_plane_deg * std::numbers::pi / 180.0;
    std::vector<Eigen::Isometry3d> poses;
    for (int k = 0; k < n; ++k) {
        bool found = false;
        for (int attempt = 0; attempt < 5000 && !found; ++attempt) {
            const double shrink = 1.0 - 0.9 * attempt / 5000.0;
            const double depth = spread.depth_min_mm + (spread.depth_max_mm - spread.depth_min_mm) * (k + u01(rng)) / n;
            const Eigen::Vector3d pos((2 * u01(rng) - 1) * shrink * half_w * depth,
                                      (2 * u01(rng) - 1) * shrink * half_h * depth, depth);
            // Wand axis: angle phi in the plane facing the middle camera, tilted out of it by up to max_tilt.
            const double phi = 2 * std::numbers::pi * u01(rng);
            const double tilt = (2 * u01(rng) - 1) * max_tilt;
            const Eigen::Vector3d view = pos.normalized();
            const Eigen::Vector3d e1 = Eigen::Vector3d::UnitY().cross(view).normalized(), e2 = view.cross(e1);
            const Eigen::Vector3d dir =
                std::cos(tilt) * (std::cos(phi) * e1 + std::sin(phi) * e2) + std::sin(tilt) * view;
            Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
            pose.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), dir).toRotationMatrix();
            pose.translation() = pos - centre * dir;
            bool ok = true;
            for (const auto& cam : rig.cameras) {
                std::vector<Eigen::Vector2d> px;
                for (double s : offsets) {
                    const Eigen::Vector3d X = pose * Eigen::Vector3d(s, 0, 0);
                    ok = ok && cam.isInFront(X, 10.0);
                    if (!ok) break;
                    px.push_back(cam.project(X));
                    ok = ok && cam.isInImage(px.back(), spread.margin_px);
                }
                for (std::size_t i = 1; ok && i < px.size(); ++i) ok = (px[i] - px[i - 1]).norm() >= spread.min_led_gap_px;
                if (!ok) break;
            }
            if (ok) {
                poses.push_back(pose);
                found = true;
            }
        }
        if (!found)
            throw Error("wandPosesForCalibration: the wand does not fit in every camera at depth stratum " +
                        std::to_string(k + 1) + " of " + std::to_string(n) + " (wand too long?)");
    }
    return poses;
}

}  // namespace trident::image_simulation
