// trident simulate calibration --target chessboard|charuco|wand --views N --out DIR [--seed S] [--board F]
//   [--wand F] [--triangular]: renders board views in the simulated rig (BRIEF section 5) and writes
//   DIR/NNNNNN_<camera>.png, DIR/board.json, DIR/truth_calibration.json, DIR/truth_board_poses.json;
//   or LED-wand frames (the tracker's LED renderer) with DIR/wand.json and DIR/truth_wand_poses.json.
#include <iostream>

#include "commands.hpp"
#include "trident/camera/simulated_rig.hpp"
#include "trident/camera_calibration/views.hpp"
#include "trident/camera_calibration/wand.hpp"

namespace trident::cli {

Runner addSimulateCalibrationCommand(CLI::App& parent) {
    struct Options {
        std::string target = "chessboard", out, board, wand;
        int views = 15;
        std::int64_t seed = 1;
        bool triangular = false;
    };
    auto opt = std::make_shared<Options>();
    auto* cmd =
        parent.add_subcommand("calibration", "Render calibration views (chessboard, ChArUco or LED wand) in the rig");
    cmd->add_option("--target", opt->target, "chessboard, charuco or wand")
        ->check(CLI::IsMember({"chessboard", "charuco", "wand"}));
    cmd->add_option("--views", opt->views, "Number of board poses (or wand frames)")->check(CLI::Range(1, 10000));
    cmd->add_option("--out", opt->out, "Output folder")->required();
    cmd->add_option("--seed", opt->seed, "Random seed")->check(CLI::NonNegativeNumber);
    cmd->add_option("--board", opt->board, "Board file (JSON) instead of the default board of --target")
        ->check(CLI::ExistingFile);
    cmd->add_option("--wand", opt->wand, "Wand file (JSON) instead of the default wand (LEDs at 0, 90, 250 mm)")
        ->check(CLI::ExistingFile);
    cmd->add_flag("--triangular", opt->triangular, "Triangular rig (middle camera raised) instead of collinear");
    return [opt]() -> int {
        namespace cc = camera_calibration;
        const auto progress = [](const std::string& stage, int done, int total) {
            std::cerr << "\r" << stage << " " << done << "/" << total << std::flush;
            if (done == total) std::cerr << "\n";
        };
        camera::RigSpec rig_spec;
        rig_spec.triangular = opt->triangular;
        if (opt->target == "wand" || !opt->wand.empty()) {
            if (!opt->board.empty() || (opt->target != "wand" && opt->target != "chessboard")) {
                std::cerr << "trident: simulate calibration: --wand goes with --target wand, not with a board\n";
                return kBadInput;
            }
            const auto spec = opt->wand.empty() ? cc::WandSpec{} : cc::loadWandSpec(opt->wand);
            const auto rig = camera::makeSimulatedRig(rig_spec);
            cc::writeSimulatedWandFrames(opt->out, rig, spec, opt->views, static_cast<std::uint64_t>(opt->seed), progress);
            std::cout << "wrote " << opt->views << " wand frames (" << rig.cameras.size() << " cameras, wand "
                      << spec.lengthMm() << " mm), wand.json, truth_calibration.json and truth_wand_poses.json to "
                      << opt->out << "\n";
            return kOk;
        }
        cc::BoardSpec spec;  // chessboard 9 x 6 inner corners, 20 mm squares
        if (!opt->board.empty()) {
            spec = cc::loadBoardSpec(opt->board);
        } else if (opt->target == "charuco") {
            spec.kind = cc::BoardSpec::Kind::CHARUCO;
            spec.cols = 10;
            spec.rows = 7;
            spec.square_mm = 20;
            spec.marker_mm = 15;
        }
        const auto rig = camera::makeSimulatedRig(rig_spec);
        cc::writeSimulatedViews(opt->out, rig, spec, opt->views, static_cast<std::uint64_t>(opt->seed), progress);
        std::cout << "wrote " << opt->views << " board views (" << rig.cameras.size()
                  << " cameras), board.json, truth_calibration.json and truth_board_poses.json to " << opt->out << "\n";
        return kOk;
    };
}

}  // namespace trident::cli
