// trident register --image-points A.csv --tracker-points B.csv [--target x,y,z ...] [--fle MM]
//                  [--outlier-factor F] [--find-correspondence] [--json]
//   --tracker-points may be a PLUS sequence file (.mha/.mhd) of a pointer touching each fiducial in turn:
//   with --tool NAME [--reference REF] and the tip from --tip x,y,z or --tool-file T.json, each place where
//   the tip rested becomes one tracker point.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "trident/config/tool_file.hpp"
#include "trident/igt/tracking_sequence.hpp"
#include "trident/registration/paired.hpp"
#include "trident/registration/point_io.hpp"
#include "trident/registration/refusal.hpp"
#include "trident/registration/result_json.hpp"

namespace trident::cli {

Runner addRegisterCommand(CLI::App& app) {
    struct Options {
        std::string image, tracker, tool, reference, tip, tool_file;
        igt::DwellOptions dwell;
        std::vector<std::string> targets;
        registration::PairedOptions paired;
        bool json = false;
    };
    auto opt = std::make_shared<Options>();
    auto* cmd = app.add_subcommand("register", "Paired-point fiducial registration (reference -> image), FRE and predicted TRE");
    cmd->add_option("--image-points", opt->image, "CSV of the fiducials in the image, one \"x,y,z\" (mm) a line")
        ->required();
    cmd->add_option("--tracker-points", opt->tracker,
                    "CSV of the same fiducials measured in the reference template frame, one \"x,y,z\" a line")
        ->required();
    cmd->add_option("--target", opt->targets,
                    "Implant site x,y,z (image frame, mm) where TRE is predicted; repeatable (--target=-1,2,3 for negatives)");
    cmd->add_option("--fle", opt->paired.fle_mm, "RMS fiducial localisation error of a pair, mm (default 0.25)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--outlier-factor", opt->paired.outlier_factor,
                    "Flag a fiducial whose leave-one-out residual exceeds this many expected errors (default 3)")
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--find-correspondence", opt->paired.find_correspondence,
                  "The tracker points are in unknown order: pair them by their mutual distances");
    cmd->add_option("--tool", opt->tool, "With a sequence file: the pointer tool");
    cmd->add_option("--reference", opt->reference, "With a sequence file: poses relative to this tool (default: tracker)");
    cmd->add_option("--tip", opt->tip, "With a sequence file: the pointer's tip x,y,z in its tool frame, mm");
    cmd->add_option("--tool-file", opt->tool_file, "With a sequence file: the pointer's tool definition (its tip)")
        ->check(CLI::ExistingFile);
    cmd->add_option("--dwell-motion", opt->dwell.max_motion_mm, "Largest tip motion within one touch, mm (default 0.5)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--dwell-frames", opt->dwell.min_frames, "Fewest frames of one touch (default 10)")
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--json", opt->json, "JSON on stdout");
    return [opt]() -> int {
        namespace reg = registration;
        const auto fixed = reg::readPointsCsv(opt->image);
        const auto ext = std::filesystem::path(opt->tracker).extension().string();
        std::vector<Eigen::Vector3d> moving;
        std::vector<igt::DwellPoint> touches;
        if (ext == ".mha" || ext == ".mhd") {
            if (opt->tool.empty()) throw ConfigError("--tool", "a PLUS sequence file needs --tool NAME (" + opt->tracker + ")");
            Eigen::Vector3d tip;
            if (!opt->tip.empty()) {
                tip = reg::parsePoint(opt->tip, "--tip");
            } else if (!opt->tool_file.empty()) {
                const auto tool = config::loadToolFile(opt->tool_file);
                if (!tool.tip) throw ConfigError(opt->tool_file, "the tool definition has no \"tip\"");
                tip = *tool.tip;
            } else {
                throw ConfigError("--tip", "a sequence file needs the pointer's tip: --tip x,y,z or --tool-file T.json");
            }
            igt::ToolPoseOptions po;
            if (!opt->reference.empty()) po.reference = opt->reference;
            const auto recording = igt::readToolPoses(opt->tracker, opt->tool, po);
            touches = igt::dwellPoints(recording, tip, opt->dwell);
            for (const auto& t : touches) moving.push_back(t.point);
            if (!opt->json) std::cout << recording.summary() << "\n";
            if (touches.size() != fixed.size() && !opt->paired.find_correspondence) {
                std::cerr << "trident: " << opt->tracker << ": " << touches.size() << " touches found, "
                          << fixed.size() << " image fiducials in " << opt->image
                          << "; hold the tip still on each fiducial, or pass --find-correspondence\n";
                return kBadInput;
            }
        } else {
            const std::pair<const char*, const std::string*> sequence_only[] = {
                {"--tool", &opt->tool}, {"--reference", &opt->reference}, {"--tip", &opt->tip}, {"--tool-file", &opt->tool_file}};
            for (const auto& [flag, value] : sequence_only) {
                if (!value->empty())
                    throw ConfigError(flag, std::string("only a PLUS sequence file (.mha/.mhd) takes ") + flag);
            }
            moving = reg::readPointsCsv(opt->tracker);
        }
        std::vector<Eigen::Vector3d> targets;
        for (std::size_t i = 0; i < opt->targets.size(); ++i) {
            targets.push_back(reg::parsePoint(opt->targets[i], "--target " + std::to_string(i + 1)));
        }
        try {
            const auto result = reg::registerPoints(fixed, moving, targets, opt->paired);
            if (opt->json) {
                auto j = reg::toJson(result, targets, opt->paired);
                for (const auto& t : touches) {
                    j["touches"].push_back({{"point", {t.point.x(), t.point.y(), t.point.z()}}, {"frames", t.frames},
                                            {"rms_mm", t.rms_mm}, {"begin_s", t.begin_s}, {"end_s", t.end_s},
                                            {"source", t.source}});
                }
                std::cout << j.dump(2) << "\n";
                return kOk;
            }
            std::ostringstream o;
            o << std::fixed << std::setprecision(3);
            for (std::size_t i = 0; i < touches.size(); ++i) {
                o << "  touch " << i + 1 << ": " << touches[i].frames << " frames, RMS " << touches[i].rms_mm << " mm ("
                  << touches[i].source << ")\n";
            }
            o << "registration " << result.moving_to_fixed.describe() << ", " << fixed.size() << " fiducials\n";
            const auto& m = result.moving_to_fixed.matrix().matrix();
            for (int r = 0; r < 3; ++r) {
                o << "  [" << std::setw(9) << m(r, 0) << " " << std::setw(9) << m(r, 1) << " " << std::setw(9) << m(r, 2)
                  << " | " << std::setw(10) << m(r, 3) << "]\n";
            }
            for (std::size_t i = 0; i < result.fre_mm.size(); ++i) {
                o << "  fiducial " << i + 1 << " (tracker point " << result.correspondence[i] + 1 << "): FRE "
                  << result.fre_mm[i] << " mm" << (static_cast<int>(i) == result.outlier ? "  <- outlier" : "") << "\n";
            }
            o << "  FRE RMS " << result.fre_rms_mm << " mm (FLE " << opt->paired.fle_mm << " mm)\n";
            for (std::size_t i = 0; i < targets.size(); ++i) {
                o << "  target " << i + 1 << " (" << targets[i].x() << ", " << targets[i].y() << ", " << targets[i].z()
                  << "): predicted TRE " << result.predicted_tre_mm[i] << " mm\n";
            }
            for (const auto& w : result.warnings) o << "  warning: " << w << "\n";
            std::cout << o.str();
            return kOk;
        } catch (const reg::RegistrationRefused& e) {
            std::cerr << "trident: registration refused: " << e.what() << "\n";
            return kBadInput;
        }
    };
}

}  // namespace trident::cli
