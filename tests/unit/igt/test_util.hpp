#pragma once
// Shared helpers of the igt unit tests: temporary folders, files, a known tracking stream.
#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <unistd.h>

#include "trident/sdk/tracker.hpp"

namespace igt_test {

inline std::filesystem::path tempDir(const std::string& name) {
    const auto d = std::filesystem::temp_directory_path() / ("trident-igt-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

inline void writeText(const std::filesystem::path& f, const std::string& text) {
    std::ofstream o(f, std::ios::binary);
    o << text;
}

inline Eigen::Isometry3d pose(double rx, double ry, double rz, const Eigen::Vector3d& t) {
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.rotate(Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
             Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()));
    m.pretranslate(t);
    return m;
}

// Frame i of a stream with a moving "handpiece" and a fixed "reference": statuses cycle through
// every ToolStatus, some frames without a pose, a blocked camera now and then.
inline trident::TrackingFrame streamFrame(std::uint64_t i, trident::SteadyClock::time_point t0 = {}) {
    using namespace trident;
    TrackingFrame f;
    f.timestamp.time = t0 + std::chrono::microseconds(static_cast<std::int64_t>(i) * 3333);
    f.timestamp.frame_index = 1000 + i;
    f.cameras = {{"left", CameraStatus::OK}, {"middle", CameraStatus::OK},
                 {"right", i % 7 == 3 ? CameraStatus::BLOCKED : CameraStatus::OK}};
    const double a = 0.01 * static_cast<double>(i);
    ToolPose h;
    h.name = "handpiece";
    h.status = kAllToolStatuses[i % kAllToolStatuses.size()];
    if (h.status != ToolStatus::MISSING && i % 5 != 4) {
        h.pose = RigidTransform("handpiece", frames::kTracker, pose(a, 0.3 - a, 0.1, {10 + a, -20.5 * a, 900 - a}));
        h.fre_mm = 0.01 * static_cast<double>(i % 13);
    }
    h.cameras_used = {"left", "middle"};
    ToolPose r;
    r.name = "reference";
    r.status = i % 11 == 5 ? ToolStatus::MISSING : ToolStatus::OK;
    if (r.status == ToolStatus::OK) {
        r.pose = RigidTransform("reference", frames::kTracker, pose(3.0, 0.0, 0.2, {40, 80, 880}));
        r.fre_mm = 0.05;
    }
    f.tools = {h, r};
    return f;
}

}  // namespace igt_test
