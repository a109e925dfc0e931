// trident calibrate cameras --frames DIR --board board.json --out CAL.json [--yaml F.yml] [--json]
//   Trinocular calibration (paper section 2.1.1, eqs. 1-6) from board views in the BRIEF section 4
//   frame layout: per-camera and per-view reprojection RMS, dropped views, warnings.
#include <cmath>
#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "trident/camera/calibration_file.hpp"
#include "trident/camera_calibration/views.hpp"

namespace trident::cli {

Runner addCalibrateCamerasCommand(CLI::App& parent) {
    struct Options {
        std::string frames, board, wand, out, yaml, world = "middle";
        int min_views = 6;
        bool estimate_k3 = false, json = false;
    };
    auto opt = std::make_shared<Options>();
    auto* cmd = parent.add_subcommand("cameras", "Trinocular camera calibration (eqs. 1-6)");
    cmd->add_option("--frames", opt->frames, "Folder of NNNNNN_<camera>.png board views")
        ->required()
        ->check(CLI::ExistingDirectory);
    auto* board = cmd->add_option("--board", opt->board, "Board file (JSON, see docs/camera-calibration.md)")
                      ->check(CLI::ExistingFile);
    auto* wand = cmd->add_option("--wand", opt->wand, "LED wand file (JSON) instead of a board (not built yet)");
    board->excludes(wand);
    cmd->add_option("--out", opt->out, "Calibration file to write (BRIEF section 4 JSON)")->required();
    cmd->add_option("--yaml", opt->yaml, "Also write an OpenCV YAML export");
    cmd->add_option("--world", opt->world, "Camera whose frame is the world");
    cmd->add_option("--min-views", opt->min_views, "Usable views needed per camera")->check(CLI::Range(3, 10000));
    cmd->add_flag("--estimate-k3", opt->estimate_k3, "Estimate k3 too (default: k1, k2, p1, p2)");
    cmd->add_flag("--json", opt->json, "JSON on stdout");
    return [opt]() -> int {
        namespace cc = camera_calibration;
        if (!opt->wand.empty()) {
            std::cerr << "trident: calibrate cameras: --wand is not built yet; use --board\n";
            return kRuntimeFailure;
        }
        if (opt->board.empty()) {
            std::cerr << "trident: calibrate cameras: --board is required\n";
            return kBadInput;
        }
        const auto spec = cc::loadBoardSpec(opt->board);
        std::vector<std::uint64_t> indices;
        const auto views = cc::readViews(opt->frames, &indices);
        cc::CalibrationOptions options;
        options.world_camera = opt->world;
        options.min_views = opt->min_views;
        options.fix_k3 = !opt->estimate_k3;
        cc::RigCalibration cal;
        try {
            cal = cc::calibrateRig(
                views, spec,
                [](const std::string& stage, int done, int total) {
                    std::cerr << "\r" << stage << " " << done << "/" << total << "      " << std::flush;
                    if (done == total) std::cerr << "\n";
                },
                options);
        } catch (const cc::CalibrationRefused& e) {
            std::cerr << "\ntrident: calibration refused: " << e.what() << "\n";
            return kBadInput;
        }
        camera::saveCalibration(cal.rig, opt->out);
        if (!opt->yaml.empty()) cc::saveOpenCvYaml(cal.rig, opt->yaml);
        const auto& r = cal.report;
        if (opt->json) {
            config::Json j;
            j["calibration"] = camera::toJson(cal.rig);
            j["report"] = cc::toJson(r);
            config::Json idx = config::Json::array();
            for (auto i : indices) idx.push_back(i);
            j["frame_indices"] = idx;
            j["out"] = opt->out;
            std::cout << j.dump(2) << "\n";
            return kOk;
        }
        std::cout << std::fixed << std::setprecision(3);
        std::cout << r.views_used << " board views used, bundle adjustment RMS " << r.ba_rms_px << " px ("
                  << r.ba_iterations << " iterations)\n";
        for (const auto& c : cal.rig.cameras) {
            const auto& K = c.K();
            std::cout << "  " << c.name() << ": RMS " << r.camera_rms_px.at(c.name()) << " px (Zhang "
                      << r.zhang_rms_px.at(c.name()) << " px), fx " << K(0, 0) << " fy " << K(1, 1) << " cx "
                      << K(0, 2) << " cy " << K(1, 2) << ", distance to " << opt->world << " "
                      << c.center().norm() << " mm, image coverage " << std::setprecision(0)
                      << 100 * r.image_coverage.at(c.name()) << "%" << std::setprecision(3) << "\n";
        }
        std::cout << "per-view RMS (px):\n  view   ";
        for (const auto& c : cal.rig.cameras) std::cout << std::setw(9) << c.name();
        std::cout << "\n";
        std::size_t n = 0;
        for (const auto& [cam, v] : r.view_rms_px) n = std::max(n, v.size());
        for (std::size_t v = 0; v < n; ++v) {
            std::cout << "  " << std::setw(6) << (v < indices.size() ? indices[v] : v) << " ";
            for (const auto& c : cal.rig.cameras) {
                const auto& vr = r.view_rms_px.at(c.name());
                if (v < vr.size() && std::isfinite(vr[v])) std::cout << std::setw(9) << vr[v];
                else std::cout << std::setw(9) << "-";
            }
            std::cout << "\n";
        }
        for (const auto& d : r.dropped_views) std::cout << "  dropped: " << d << "\n";
        for (const auto& w : r.warnings) std::cout << "  warning: " << w << "\n";
        std::cout << "wrote " << opt->out << (opt->yaml.empty() ? "" : " and " + opt->yaml) << "\n";
        return kOk;
    };
}

}  // namespace trident::cli
