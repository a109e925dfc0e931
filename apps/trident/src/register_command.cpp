// trident register --image-points A.csv --tracker-points B.csv [--target x,y,z ...] [--fle MM]
//                  [--outlier-factor F] [--ordered] [--site SITE.json]
//                  [--verify-image x,y,z --verify-tracker x,y,z ...] [--json]
//   The tracker points are paired with the image fiducials by their mutual distances (any order, extra
//   or missing points named); --ordered asserts the given order. Outliers are excluded and the fit redone;
//   a fit beyond the site's limits (registration.max_fre_mm, registration.max_fiducial_error_mm) is refused
//   with exit 2, and so is a verification landmark beyond registration.max_verification_error_mm.
//   --tracker-points may be a PLUS sequence file (.mha/.mhd) of a pointer touching each fiducial in turn:
//   with --tool NAME [--reference REF] and the tip from --tip x,y,z or --tool-file T.json, each place where
//   the tip rested becomes one tracker point.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "trident/config/tool_file.hpp"
#include "trident/igt/touch_detector.hpp"
#include "trident/igt/tracking_sequence.hpp"
#include "trident/kernel/site_config.hpp"
#include "trident/registration/paired.hpp"
#include "trident/registration/point_io.hpp"
#include "trident/registration/refusal.hpp"
#include "trident/registration/result_json.hpp"

namespace trident::cli {
namespace {

namespace reg = registration;

struct Options {
    std::string image, tracker, tool, reference, tip, tool_file, site;
    igt::TouchOptions touch;
    std::vector<std::string> targets, verify_image, verify_tracker;
    reg::PairedOptions paired;
    double max_verification_error_mm = reg::kDefaultMaxVerificationErrorMm;
    bool json = false, find_correspondence = false;
};

// The tracker points of a PLUS sequence file: one per touch (repeated touches merged; rests are
// touches too, and the pairing leaves them out).
std::vector<Eigen::Vector3d> touchesOf(const Options& opt, std::vector<igt::Touch>& touches) {
    if (opt.tool.empty()) throw ConfigError("--tool", "a PLUS sequence file needs --tool NAME (" + opt.tracker + ")");
    Eigen::Vector3d tip;
    if (!opt.tip.empty()) {
        tip = reg::parsePoint(opt.tip, "--tip");
    } else if (!opt.tool_file.empty()) {
        const auto tool = config::loadToolFile(opt.tool_file);
        if (!tool.tip) throw ConfigError(opt.tool_file, "the tool definition has no \"tip\"");
        tip = *tool.tip;
    } else {
        throw ConfigError("--tip", "a sequence file needs the pointer's tip: --tip x,y,z or --tool-file T.json");
    }
    igt::ToolPoseOptions po;
    if (!opt.reference.empty()) po.reference = opt.reference;
    const auto recording = igt::readToolPoses(opt.tracker, opt.tool, po);
    const auto detection = igt::detectTouches(recording, tip, opt.touch);
    touches = detection.touches;
    if (!opt.json) {
        std::cout << recording.summary() << "\n"
                  << "tip jitter at rest " << reg::formatNumber(detection.jitter_mm) << " mm, touch tolerance "
                  << reg::formatNumber(detection.tolerance_mm) << " mm; " << touches.size() << " touches\n";
    }
    if (touches.empty()) {
        throw ConfigError(opt.tracker, "no touch found: the pointer's tip never rested for " +
                                           reg::formatNumber(opt.touch.min_duration_s) + " s within " +
                                           reg::formatNumber(detection.tolerance_mm) + " mm");
    }
    std::vector<Eigen::Vector3d> moving;
    for (const auto& t : touches) moving.push_back(t.point);
    return moving;
}

// The site's registration limits over the library's defaults.
void applySite(Options& opt) {
    if (opt.site.empty()) return;
    const auto site = kernel::loadSiteConfig(opt.site);
    if (site.registration.max_fre_mm) opt.paired.max_fre_mm = *site.registration.max_fre_mm;
    if (site.registration.max_fiducial_error_mm) opt.paired.max_fiducial_error_mm = *site.registration.max_fiducial_error_mm;
    if (site.registration.max_verification_error_mm) {
        opt.max_verification_error_mm = *site.registration.max_verification_error_mm;
    }
}

std::string point(const Eigen::Vector3d& p) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(3) << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
    return s.str();
}

std::string describe(const reg::PairedResult& r, const std::vector<Eigen::Vector3d>& targets,
                     const std::vector<reg::LandmarkCheck>& checks, const std::vector<igt::Touch>& touches,
                     const Options& opt) {
    std::ostringstream o;
    o << std::fixed << std::setprecision(3);
    for (std::size_t i = 0; i < touches.size(); ++i) {
        o << "  touch " << i + 1 << ": " << touches[i].frames << " frames, RMS " << touches[i].rms_mm << " mm ("
          << touches[i].source << (touches[i].merged > 1 ? ", " + std::to_string(touches[i].merged) + " touches merged" : "")
          << ")\n";
    }
    o << "registration " << r.moving_to_fixed.describe() << ": " << r.used.size() << " of " << r.fre_mm.size()
      << " fiducials used, " << (opt.paired.ordered ? "in the given order" : "paired by their mutual distances") << "\n";
    const auto& m = r.moving_to_fixed.matrix().matrix();
    for (int row = 0; row < 3; ++row) {
        o << "  [" << std::setw(9) << m(row, 0) << " " << std::setw(9) << m(row, 1) << " " << std::setw(9) << m(row, 2)
          << " | " << std::setw(10) << m(row, 3) << "]\n";
    }
    for (std::size_t i = 0; i < r.fre_mm.size(); ++i) {
        o << "  fiducial " << i + 1;
        if (r.correspondence[i] >= 0) {
            o << " (tracker point " << r.correspondence[i] + 1 << "): FRE " << r.fre_mm[i] << " mm\n";
            continue;
        }
        const auto x = std::find_if(r.outliers.begin(), r.outliers.end(),
                                    [&](const reg::ExcludedFiducial& e) { return e.fixed_index == static_cast<int>(i); });
        if (x != r.outliers.end()) {
            o << ": excluded, an outlier " << x->error_mm << " mm off (tracker point " << x->moving_index + 1 << ")\n";
        } else {
            o << ": missing, no tracker point matches it\n";
        }
    }
    for (int j : r.extra_moving) o << "  tracker point " << j + 1 << ": matches no fiducial, left out\n";
    if (r.before_exclusion) {
        const auto& b = *r.before_exclusion;
        o << "  before excluding the outliers: FRE RMS " << b.fre_rms_mm << " mm over " << b.fiducials
          << " fiducials; excluding them moved the registration by " << b.translation_change_mm << " mm and "
          << b.rotation_change_deg << " deg\n";
    }
    o << "  FRE RMS " << r.fre_rms_mm << " mm (limit " << opt.paired.max_fre_mm << "), largest " << r.max_fre_mm
      << " mm (limit " << opt.paired.max_fiducial_error_mm << "), FLE " << opt.paired.fle_mm << " mm\n";
    for (std::size_t i = 0; i < targets.size(); ++i) {
        o << "  target " << i + 1 << " " << point(targets[i]) << ": predicted TRE " << r.predicted_tre_mm[i]
          << " mm from the " << r.used.size() << " fiducials used\n";
    }
    for (std::size_t i = 0; i < checks.size(); ++i) {
        o << "  verification landmark " << i + 1 << " " << point(checks[i].image_mm) << ": " << checks[i].distance_mm
          << " mm from where the registration puts it (limit " << checks[i].limit_mm << ")"
          << (checks[i].alarm ? "  ALARM" : "") << "\n";
    }
    for (const auto& w : r.warnings) o << "  warning: " << w << "\n";
    return o.str();
}

}  // namespace

Runner addRegisterCommand(CLI::App& app) {
    auto opt = std::make_shared<Options>();
    auto* cmd = app.add_subcommand("register", "Paired-point fiducial registration (reference -> image), FRE and predicted TRE");
    cmd->add_option("--image-points", opt->image, "CSV of the fiducials in the image, one \"x,y,z\" (mm) a line")
        ->required();
    cmd->add_option("--tracker-points", opt->tracker,
                    "CSV of the fiducials measured in the reference template frame (any order, extra or missing "
                    "points allowed), or a PLUS sequence file of a pointer touching them")
        ->required();
    cmd->add_option("--target", opt->targets,
                    "Implant site x,y,z (image frame, mm) where TRE is predicted; repeatable (--target=-1,2,3 for negatives)");
    cmd->add_option("--fle", opt->paired.fle_mm, "RMS fiducial localisation error of a pair, mm (default 0.25)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--outlier-factor", opt->paired.outlier_factor,
                    "Exclude a fiducial whose leave-one-out residual exceeds this many expected errors (default 3)")
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--ordered", opt->paired.ordered,
                  "The tracker points are in the image fiducials' order: pair them as given, refuse when they do not fit");
    cmd->add_flag("--find-correspondence", opt->find_correspondence,
                  "Pair the points by their mutual distances (the default; kept for older scripts)");
    cmd->add_option("--site", opt->site,
                    "Site file whose \"registration\" limits apply (max_fre_mm, max_fiducial_error_mm, "
                    "max_verification_error_mm)")
        ->check(CLI::ExistingFile);
    cmd->add_option("--verify-image", opt->verify_image,
                    "A landmark not used for the registration, x,y,z in the image (mm); repeatable, with --verify-tracker");
    cmd->add_option("--verify-tracker", opt->verify_tracker,
                    "The same landmark touched, x,y,z in the reference frame (mm); one per --verify-image");
    cmd->add_option("--tool", opt->tool, "With a sequence file: the pointer tool");
    cmd->add_option("--reference", opt->reference, "With a sequence file: poses relative to this tool (default: tracker)");
    cmd->add_option("--tip", opt->tip, "With a sequence file: the pointer's tip x,y,z in its tool frame, mm");
    cmd->add_option("--tool-file", opt->tool_file, "With a sequence file: the pointer's tool definition (its tip)")
        ->check(CLI::ExistingFile);
    cmd->add_option("--dwell-motion", opt->touch.max_motion_mm,
                    "Touch tolerance: largest tip motion within one touch, mm (default: 5 times the pointer's "
                    "measured jitter at rest, 0.5 to 3 mm)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--dwell-frames", opt->touch.min_frames, "Fewest frames of one touch (default 5)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--dwell-time", opt->touch.min_duration_s, "Shortest touch, s (default 0.5)")
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--json", opt->json, "JSON on stdout (also for a refusal, with \"accepted\": false)");
    return [opt]() -> int {
        if (opt->find_correspondence && opt->paired.ordered) {
            throw ConfigError("--ordered", "--ordered and --find-correspondence contradict each other");
        }
        applySite(*opt);
        const auto fixed = reg::readPointsCsv(opt->image);
        const auto ext = std::filesystem::path(opt->tracker).extension().string();
        std::vector<Eigen::Vector3d> moving;
        std::vector<igt::Touch> touches;
        if (ext == ".mha" || ext == ".mhd") {
            moving = touchesOf(*opt, touches);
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
        if (opt->verify_image.size() != opt->verify_tracker.size()) {
            throw ConfigError("--verify-tracker", "each --verify-image needs its --verify-tracker: " +
                                                      std::to_string(opt->verify_image.size()) + " and " +
                                                      std::to_string(opt->verify_tracker.size()) + " given");
        }
        nlohmann::json touches_json = nlohmann::json::array();
        for (const auto& t : touches) {
            touches_json.push_back({{"point", {t.point.x(), t.point.y(), t.point.z()}}, {"frames", t.frames},
                                    {"rms_mm", t.rms_mm}, {"begin_s", t.begin_s}, {"end_s", t.end_s}, {"source", t.source},
                                    {"merged", t.merged}});
        }
        try {
            const auto result = reg::registerPoints(fixed, moving, targets, opt->paired);
            std::vector<reg::LandmarkCheck> checks;
            for (std::size_t i = 0; i < opt->verify_image.size(); ++i) {
                const std::string n = std::to_string(i + 1);
                checks.push_back(reg::checkLandmark(result.moving_to_fixed, reg::parsePoint(opt->verify_image[i], "--verify-image " + n),
                                                    reg::parsePoint(opt->verify_tracker[i], "--verify-tracker " + n),
                                                    opt->max_verification_error_mm));
            }
            const auto alarm = std::find_if(checks.begin(), checks.end(), [](const reg::LandmarkCheck& c) { return c.alarm; });
            if (opt->json) {
                auto j = reg::toJson(result, targets, opt->paired);
                if (!touches.empty()) j["touches"] = touches_json;
                j["verification"] = nlohmann::json::array();
                for (const auto& c : checks) j["verification"].push_back(reg::toJson(c));
                if (alarm != checks.end()) {
                    j["accepted"] = false;
                    j["reason"] = "verification";
                }
                std::cout << j.dump(2) << "\n";
            } else {
                std::cout << describe(result, targets, checks, touches, *opt);
            }
            if (alarm != checks.end()) {
                std::cerr << "trident: registration verification ALARM: landmark " << (alarm - checks.begin()) + 1 << " lies "
                          << reg::formatNumber(alarm->distance_mm) << " mm from where the registration puts it (limit "
                          << reg::formatNumber(alarm->limit_mm)
                          << " mm, registration.max_verification_error_mm): do not use this registration; register again\n";
                return kBadInput;
            }
            return kOk;
        } catch (const reg::FitRefused& e) {
            if (opt->json) {
                auto j = reg::toJson(e, opt->paired);
                if (!touches.empty()) j["touches"] = touches_json;
                std::cout << j.dump(2) << "\n";
            }
            std::cerr << "trident: registration refused: " << e.what() << "\n";
            return kBadInput;
        } catch (const reg::RegistrationRefused& e) {
            std::cerr << "trident: registration refused: " << e.what() << "\n";
            return kBadInput;
        }
    };
}

}  // namespace trident::cli
