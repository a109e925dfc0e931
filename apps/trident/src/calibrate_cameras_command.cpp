// trident calibrate cameras --frames DIR --board board.json --out CAL.json [--yaml F.yml] [--json]
// trident calibrate cameras --frames DIR --wand wand.json (--intrinsics CAL.json | --focal-px F)
//                           [--refine-intrinsics] [--min-frames N] --out CAL.json [--yaml F.yml] [--json]
//   Trinocular calibration (paper section 2.1.1, eqs. 1-6) from board views or LED-wand frames in the
//   BRIEF section 4 frame layout: per-camera reprojection RMS, per-view RMS (board) or the wand-length
//   error (wand), dropped views / rejected frames, warnings.
#include <cmath>
#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "trident/camera/calibration_file.hpp"
#include "trident/camera_calibration/views.hpp"
#include "trident/camera_calibration/wand.hpp"
#include "trident/frame_io/frame_folder.hpp"

namespace trident::cli {
namespace {

void showProgress(const std::string& stage, int done, int total) {
    std::cerr << "\r" << stage << " " << done << "/" << total << "      " << std::flush;
    if (done == total) std::cerr << "\n";
}

struct WandArgs {
    std::string frames, wand, intrinsics, out, yaml, world;
    double focal_px = 0;
    int min_frames = 20;
    bool refine = false, json = false;
};

// The intrinsics to start from: every camera of a calibration file (BRIEF section 4 JSON, or the
// OpenCV YAML export), or nominal ones (focal length in pixels, centred principal point, no distortion)
// for the image size of the frames.
std::map<std::string, camera::Intrinsics> startIntrinsics(const WandArgs& a, const camera_calibration::FrameFolder& ff) {
    std::map<std::string, camera::Intrinsics> out;
    if (!a.intrinsics.empty()) {
        const std::filesystem::path p(a.intrinsics);
        const auto ext = p.extension().string();
        const auto rig = ext == ".yml" || ext == ".yaml" ? camera_calibration::loadOpenCvYaml(p) : camera::loadCalibration(p);
        for (const auto& cam : ff.cameras) {
            const auto* c = rig.find(cam);
            if (!c)
                throw ConfigError(a.intrinsics, "no camera \"" + cam + "\" (the frames in " + a.frames +
                                                    " have it); expected intrinsics for every camera");
            out[cam] = c->intrinsics();
        }
        return out;
    }
    for (const auto& cam : ff.cameras) {
        for (const auto i : ff.indices) {
            const auto path = frame_io::framePath(ff.dir, i, cam);
            if (!std::filesystem::exists(path)) continue;
            const Image img = frame_io::readImage(path);
            out[cam] = camera_calibration::nominalIntrinsics(img.width, img.height, a.focal_px);
            break;
        }
    }
    return out;
}

int runWand(const WandArgs& a) {
    namespace cc = camera_calibration;
    if (a.intrinsics.empty() == (a.focal_px <= 0)) {
        std::cerr << "trident: calibrate cameras: --wand needs the cameras' intrinsics: give --intrinsics CAL.json "
                     "(a prior per-camera calibration) or --focal-px F (nominal), not both\n";
        return kBadInput;
    }
    const auto spec = cc::loadWandSpec(a.wand);
    const auto ff = cc::openFrameFolder(a.frames);
    const auto intr = startIntrinsics(a, ff);
    cc::WandCalibrationOptions options;
    options.world_camera = a.world;
    options.min_frames = a.min_frames;
    options.refine_intrinsics = a.refine;
    cc::WandCalibration cal;
    try {
        cal = cc::calibrateRigWand(
            ff.indices.size(), [&](std::size_t v) { return ff.read(v); }, spec, intr, options, showProgress);
    } catch (const cc::CalibrationRefused& e) {
        std::cerr << "\ntrident: calibration refused: " << e.what() << "\n";
        return kBadInput;
    }
    camera::saveCalibration(cal.rig, a.out);
    if (!a.yaml.empty()) cc::saveOpenCvYaml(cal.rig, a.yaml);
    const auto& r = cal.report;
    if (a.json) {
        config::Json j;
        j["calibration"] = camera::toJson(cal.rig);
        j["report"] = cc::toJson(r);
        j["wand"] = cc::toJson(spec);
        config::Json idx = config::Json::array();
        for (auto i : ff.indices) idx.push_back(i);
        j["frame_indices"] = idx;
        j["intrinsics_from"] = a.intrinsics.empty() ? "nominal, focal " + std::to_string(a.focal_px) + " px" : a.intrinsics;
        j["out"] = a.out;
        std::cout << j.dump(2) << "\n";
        return kOk;
    }
    std::cout << std::fixed << std::setprecision(3);
    std::cout << r.frames_used << " of " << r.frames_total << " wand frames used (" << r.frames_total - r.frames_used
              << " rejected), bundle adjustment RMS " << r.ba_rms_px << " px (" << r.ba_iterations
              << " iterations), wand " << r.wand_length_mm << " mm, intrinsics "
              << (r.intrinsics_refined ? "refined" : "held") << "\n";
    for (const auto& c : cal.rig.cameras) {
        const auto& K = c.K();
        std::cout << "  " << c.name() << ": RMS " << r.camera_rms_px.at(c.name()) << " px, "
                  << r.camera_frames.at(c.name()) << " frames, fx " << K(0, 0) << " fy " << K(1, 1) << " cx "
                  << K(0, 2) << " cy " << K(1, 2) << ", distance to " << a.world << " " << c.center().norm()
                  << " mm, image coverage " << std::setprecision(0) << 100 * r.image_coverage.at(c.name()) << "%"
                  << std::setprecision(3);
        if (r.essential_inliers.count(c.name()))
            std::cout << ", essential-matrix inliers " << r.essential_inliers.at(c.name());
        std::cout << "\n";
    }
    std::cout << "wand length error (end LEDs triangulated in each frame): mean " << r.length_error_mean_mm
              << " mm, std " << r.length_error_std_mm << " mm, worst " << r.length_error_worst_mm << " mm\n";
    std::cout << "depth range " << std::setprecision(0) << r.depth_min_seen_mm << "-" << r.depth_max_seen_mm
              << " mm\n" << std::setprecision(3);
    const std::size_t shown = 20;
    for (std::size_t i = 0; i < r.rejected.size() && i < shown; ++i) std::cout << "  rejected: " << r.rejected[i] << "\n";
    if (r.rejected.size() > shown)
        std::cout << "  ... and " << r.rejected.size() - shown << " more rejections (all in --json)\n";
    for (const auto& w : r.warnings) std::cout << "  warning: " << w << "\n";
    std::cout << "wrote " << a.out << (a.yaml.empty() ? "" : " and " + a.yaml) << "\n";
    return kOk;
}

}  // namespace

Runner addCalibrateCamerasCommand(CLI::App& parent) {
    struct Options {
        std::string frames, board, wand, intrinsics, out, yaml, world = "middle";
        int min_views = 6, min_frames = 20;
        double focal_px = 0;
        bool estimate_k3 = false, refine_intrinsics = false, json = false;
    };
    auto opt = std::make_shared<Options>();
    auto* cmd = parent.add_subcommand("cameras", "Trinocular camera calibration (eqs. 1-6)");
    cmd->add_option("--frames", opt->frames, "Folder of NNNNNN_<camera>.png board views or wand frames")
        ->required()
        ->check(CLI::ExistingDirectory);
    auto* board = cmd->add_option("--board", opt->board, "Board file (JSON, see docs/camera-calibration.md)")
                      ->check(CLI::ExistingFile);
    auto* wand = cmd->add_option("--wand", opt->wand, "LED wand file (JSON) instead of a board")
                     ->check(CLI::ExistingFile);
    board->excludes(wand);
    auto* intrinsics =
        cmd->add_option("--intrinsics", opt->intrinsics,
                        "Wand: calibration file (JSON or OpenCV YAML) whose intrinsics to use; extrinsics ignored")
            ->check(CLI::ExistingFile);
    auto* focal = cmd->add_option("--focal-px", opt->focal_px,
                                  "Wand: nominal focal length in pixels (centred principal point, no distortion)")
                      ->check(CLI::Range(1.0, 1e6));
    intrinsics->excludes(focal);
    auto* refine = cmd->add_flag("--refine-intrinsics", opt->refine_intrinsics,
                                 "Wand: also refine fx, fy, cx, cy, k1, k2 in the bundle adjustment");
    auto* min_frames = cmd->add_option("--min-frames", opt->min_frames, "Wand: frames each camera must share with the world camera")
                           ->check(CLI::Range(5, 100000));
    for (auto* o : {intrinsics, focal, refine, min_frames}) o->needs(wand);
    cmd->add_option("--out", opt->out, "Calibration file to write (BRIEF section 4 JSON)")->required();
    cmd->add_option("--yaml", opt->yaml, "Also write an OpenCV YAML export");
    cmd->add_option("--world", opt->world, "Camera whose frame is the world");
    cmd->add_option("--min-views", opt->min_views, "Usable views needed per camera")->check(CLI::Range(3, 10000));
    cmd->add_flag("--estimate-k3", opt->estimate_k3, "Estimate k3 too (default: k1, k2, p1, p2)");
    cmd->add_flag("--json", opt->json, "JSON on stdout");
    return [opt]() -> int {
        namespace cc = camera_calibration;
        if (!opt->wand.empty()) {
            return runWand({opt->frames, opt->wand, opt->intrinsics, opt->out, opt->yaml, opt->world, opt->focal_px,
                            opt->min_frames, opt->refine_intrinsics, opt->json});
        }
        if (opt->board.empty()) {
            std::cerr << "trident: calibrate cameras: --board or --wand is required\n";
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
            cal = cc::calibrateRig(views, spec, showProgress, options);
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
