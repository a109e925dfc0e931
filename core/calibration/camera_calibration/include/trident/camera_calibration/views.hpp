#pragma once
// Calibration views on disk (BRIEF section 4 frame layout: DIR/NNNNNN_<camera>.png, a missing file =
// that camera did not see the view) and their simulation in the rig.
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "trident/camera/rig.hpp"
#include "trident/camera_calibration/board.hpp"
#include "trident/camera_calibration/calibration.hpp"

namespace trident::camera_calibration {

// Every frame index of the folder, as views[v][camera] (views in index order). Throws ConfigError
// naming the folder or file when it holds no frames or an image cannot be read.
std::vector<std::map<std::string, cv::Mat>> readViews(const std::filesystem::path& dir,
                                                      std::vector<std::uint64_t>* indices = nullptr);

struct SimulatedViews {
    std::vector<Eigen::Isometry3d> board_to_world;  // per view
};

// Renders n board poses spread over the working volume in every camera of `rig` and writes
// DIR/NNNNNN_<camera>.png, DIR/board.json and DIR/truth_calibration.json (the rig, BRIEF section 4)
// and DIR/truth_board_poses.json. Deterministic with the seed.
SimulatedViews writeSimulatedViews(const std::filesystem::path& dir, const camera::CameraRig& rig,
                                   const BoardSpec& spec, int n, std::uint64_t seed, const Progress& progress = {});

}  // namespace trident::camera_calibration
