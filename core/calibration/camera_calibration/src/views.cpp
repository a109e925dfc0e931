#include "trident/camera_calibration/views.hpp"

#include <fstream>
#include <iomanip>
#include <set>

#include "trident/camera/calibration_file.hpp"
#include "trident/camera_calibration/board_target.hpp"
#include "trident/frame_io/frame_folder.hpp"

namespace trident::camera_calibration {

std::vector<std::map<std::string, cv::Mat>> readViews(const std::filesystem::path& dir,
                                                      std::vector<std::uint64_t>* indices) {
    const auto idx = frame_io::listFrameIndices(dir);
    if (idx.empty()) throw ConfigError(dir.string(), "no frames NNNNNN_<camera>.png in this folder");
    std::set<std::string> cameras;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        const auto us = name.find('_');
        if (us == 6 && e.path().extension() == ".png") cameras.insert(name.substr(7, name.size() - 11));
    }
    std::vector<std::map<std::string, cv::Mat>> views;
    for (const auto i : idx) {
        std::map<std::string, cv::Mat> v;
        for (const auto& cam : cameras) {
            const auto path = frame_io::framePath(dir, i, cam);
            if (!std::filesystem::exists(path)) continue;
            const Image img = frame_io::readImage(path);
            const int type = img.format == PixelFormat::Mono8 ? CV_8U : CV_16U;
            v[cam] = cv::Mat(img.height, img.width, type, const_cast<std::uint8_t*>(img.bytes.data())).clone();
        }
        views.push_back(std::move(v));
    }
    if (indices) *indices = idx;
    return views;
}

SimulatedViews writeSimulatedViews(const std::filesystem::path& dir, const camera::CameraRig& rig,
                                   const BoardSpec& spec, int n, std::uint64_t seed, const Progress& progress) {
    const auto target = planarTarget(spec);
    SimulatedViews out;
    out.board_to_world = image_simulation::boardPosesForCalibration(rig, target, n, seed);
    std::filesystem::create_directories(dir);
    saveBoardSpec(spec, dir / "board.json");
    camera::saveCalibration(rig, dir / "truth_calibration.json");
    config::Json poses = config::Json::array();
    for (std::size_t v = 0; v < out.board_to_world.size(); ++v) {
        if (progress) progress("render", static_cast<int>(v), n);
        const auto images = image_simulation::renderTarget(rig, target, out.board_to_world[v], seed * 100003 + v);
        for (const auto& [cam, img] : images) frame_io::writeImage(frame_io::framePath(dir, v, cam), img);
        config::Json m = config::Json::array();
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) m.push_back(out.board_to_world[v].matrix()(r, c));
        poses.push_back({{"view", v}, {"board_to_world", m}});
    }
    if (progress) progress("render", n, n);
    std::ofstream(dir / "truth_board_poses.json") << std::setprecision(12) << poses.dump(2) << "\n";
    return out;
}

}  // namespace trident::camera_calibration
