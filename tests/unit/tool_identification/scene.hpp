#pragma once
// Synthetic scenes for the tool identification tests: realistic tools at random poses in the
// working volume (BRIEF section 5), Gaussian point noise, spurious points, known truth.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "trident/sdk/tool.hpp"
#include "trident/tool_identification/identification.hpp"

namespace trident::tool_identification::test {

// resources/tools/handpiece_t.json
inline ToolDefinition handpiece() {
    ToolDefinition t;
    t.name = "handpiece";
    t.markers = {{-40.0, 0.0, 0.0}, {35.0, 0.0, 0.0}, {0.0, 55.0, 0.0}};
    t.tip = Eigen::Vector3d(0.0, -25.0, -140.0);
    t.axis = Eigen::Vector3d(0.0, 0.17, -0.985);
    t.max_fre_mm = 0.3;
    return t;
}

// resources/tools/reference_jaw.json
inline ToolDefinition reference() {
    ToolDefinition t;
    t.name = "reference";
    t.markers = {{0.0, 0.0, 0.0}, {52.0, 0.0, 0.0}, {0.0, 71.0, 0.0}, {41.0, 58.0, 12.0}};
    t.max_fre_mm = 0.3;
    return t;
}

inline Eigen::Matrix3d randomRotation(std::mt19937& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

// A tool origin in the working volume: x +-400, y +-200, z 540..1380 mm (tracker frame).
inline Eigen::Isometry3d randomPose(std::mt19937& rng) {
    std::uniform_real_distribution<double> ux(-400, 400), uy(-200, 200), uz(540, 1380);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = randomRotation(rng);
    t.translation() = Eigen::Vector3d(ux(rng), uy(rng), uz(rng));
    return t;
}

inline Eigen::Vector3d randomInVolume(std::mt19937& rng) {
    std::uniform_real_distribution<double> ux(-412, 412), uy(-218, 218), uz(540, 1380);
    return {ux(rng), uy(rng), uz(rng)};
}

inline Eigen::Vector3d gaussian(std::mt19937& rng, double sigma) {
    std::normal_distribution<double> n(0.0, sigma);
    return {n(rng), n(rng), n(rng)};
}

struct Scene {
    std::vector<MeasuredPoint> points;
    std::vector<std::vector<int>> truth;          // per tool, per marker: point index or -1 (not in scene)
    std::vector<Eigen::Vector3d> true_positions;  // noise-free positions of every point added (by index)
    std::vector<int> owner;                       // per point: tool (order of addTool) or -1

    int add(const Eigen::Vector3d& truth_pos, const Eigen::Vector3d& measured, double sigma,
            std::vector<std::string> cams = {"left", "middle", "right"}, int group = -1, int tool = -1) {
        MeasuredPoint m;
        m.index = static_cast<int>(points.size()) * 7 + 3;  // caller ids need not be positions
        m.position = measured;
        m.covariance = Eigen::Matrix3d::Identity() * sigma * sigma;
        m.cameras = std::move(cams);
        m.hypothesis_group = group;
        points.push_back(m);
        true_positions.push_back(truth_pos);
        owner.push_back(tool);
        return m.index;
    }

    // Adds the markers of `tool` under `pose` with noise; `hidden` markers are left out.
    void addTool(const ToolDefinition& tool, const Eigen::Isometry3d& pose, double sigma, std::mt19937& rng,
                 const std::vector<int>& hidden = {}) {
        std::vector<int> ids(tool.markers.size(), -1);
        for (std::size_t i = 0; i < tool.markers.size(); ++i) {
            if (std::find(hidden.begin(), hidden.end(), static_cast<int>(i)) != hidden.end()) continue;
            const Eigen::Vector3d x = pose * tool.markers[i];
            ids[i] = add(x, x + gaussian(rng, sigma), sigma, {"left", "middle", "right"}, -1,
                         static_cast<int>(truth.size()));
        }
        truth.push_back(ids);
    }

    // Spurious points (reflections), at least `clearance` mm from every point already in the scene
    // and from the given extra positions (e.g. hidden markers).
    void addSpurious(std::mt19937& rng, int count, double sigma, const std::vector<Eigen::Vector3d>& near,
                     double near_radius, const std::vector<Eigen::Vector3d>& avoid = {}, double clearance = 5.0) {
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        int added = 0;
        while (added < count) {
            Eigen::Vector3d x;
            if (!near.empty() && added % 2 == 0) {
                const auto& c = near[static_cast<std::size_t>(added / 2) % near.size()];
                x = c + near_radius * Eigen::Vector3d(u(rng), u(rng), u(rng));
            } else {
                x = randomInVolume(rng);
            }
            bool clear = true;
            for (const auto& p : true_positions) clear = clear && (p - x).norm() >= clearance;
            for (const auto& p : avoid) clear = clear && (p - x).norm() >= clearance;
            if (!clear) continue;
            add(x, x + gaussian(rng, sigma), sigma, {"left", "middle"});
            ++added;
        }
    }

    // Shuffles the order of the points (their indices stay).
    void shuffle(std::mt19937& rng) {
        std::vector<std::size_t> order(points.size());
        std::iota(order.begin(), order.end(), 0);
        std::shuffle(order.begin(), order.end(), rng);
        std::vector<MeasuredPoint> p;
        std::vector<Eigen::Vector3d> t;
        std::vector<int> o;
        for (auto i : order) {
            p.push_back(points[i]);
            t.push_back(true_positions[i]);
            o.push_back(owner[i]);
        }
        points = std::move(p);
        true_positions = std::move(t);
        owner = std::move(o);
    }

    // The test oracle for genuine ambiguity: true if three measured points that are not all
    // markers of one tool have the distances of some ordered marker triangle of one of `tools`
    // within `tol` (mm). Such a scene holds a second triangle of a template that distances alone
    // cannot tell from the real one; the identifier must say AMBIGUOUS there, so tests that
    // demand the right answer every time draw scenes without one.
    bool hasCoincidence(const std::vector<ToolDefinition>& tools, double tol) const {
        const std::size_t n = points.size();
        auto d = [&](std::size_t a, std::size_t b) { return (points[a].position - points[b].position).norm(); };
        for (std::size_t a = 0; a < n; ++a)
            for (std::size_t b = a + 1; b < n; ++b)
                for (std::size_t c = b + 1; c < n; ++c) {
                    if (owner[a] >= 0 && owner[a] == owner[b] && owner[b] == owner[c]) continue;
                    const double dab = d(a, b), dac = d(a, c), dbc = d(b, c);
                    for (const auto& t : tools) {
                        const std::size_t m = t.markers.size();
                        for (std::size_t i = 0; i < m; ++i)
                            for (std::size_t j = 0; j < m; ++j)
                                for (std::size_t k = 0; k < m; ++k) {
                                    if (i == j || i == k || j == k) continue;
                                    if (std::abs(dab - (t.markers[i] - t.markers[j]).norm()) <= tol &&
                                        std::abs(dac - (t.markers[i] - t.markers[k]).norm()) <= tol &&
                                        std::abs(dbc - (t.markers[j] - t.markers[k]).norm()) <= tol)
                                        return true;
                                }
                    }
                }
        return false;
    }
};

// Rotation angle (deg) between two rotations.
inline double rotationErrorDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return Eigen::AngleAxisd(a * b.transpose()).angle() * 180.0 / std::numbers::pi;
}

// Pose error in the parameterisation of RigidFit::pose_covariance: (omega, tau) about the centre.
inline Eigen::Matrix<double, 6, 1> poseError(const RigidFit& fit, const Eigen::Isometry3d& truth) {
    Eigen::Matrix<double, 6, 1> e;
    const Eigen::AngleAxisd aa(fit.transform.linear() * truth.linear().transpose());
    e.head<3>() = aa.angle() * aa.axis();
    const Eigen::Vector3d mc = fit.transform.inverse() * fit.covariance_center;
    e.tail<3>() = fit.covariance_center - truth * mc;
    return e;
}

}  // namespace trident::tool_identification::test
