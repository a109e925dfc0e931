// trident register --image-points A.csv --tracker-points B.csv [--target x,y,z ...] [--fle MM]
//                  [--outlier-factor F] [--find-correspondence] [--json]
#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "trident/registration/paired.hpp"
#include "trident/registration/point_io.hpp"
#include "trident/registration/refusal.hpp"
#include "trident/registration/result_json.hpp"

namespace trident::cli {

Runner addRegisterCommand(CLI::App& app) {
    struct Options {
        std::string image, tracker;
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
    cmd->add_flag("--json", opt->json, "JSON on stdout");
    return [opt]() -> int {
        namespace reg = registration;
        const auto fixed = reg::readPointsCsv(opt->image);
        const auto moving = reg::readPointsCsv(opt->tracker);
        std::vector<Eigen::Vector3d> targets;
        for (std::size_t i = 0; i < opt->targets.size(); ++i) {
            targets.push_back(reg::parsePoint(opt->targets[i], "--target " + std::to_string(i + 1)));
        }
        try {
            const auto result = reg::registerPoints(fixed, moving, targets, opt->paired);
            if (opt->json) {
                std::cout << reg::toJson(result, targets, opt->paired).dump(2) << "\n";
                return kOk;
            }
            std::ostringstream o;
            o << std::fixed << std::setprecision(3);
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
