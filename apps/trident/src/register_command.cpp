// trident register --image-points A.csv --tracker-points B.csv [--target x,y,z ...] [--fle MM]
//                  [--outlier-factor F] [--ordered] [--site SITE.json] [--method PLUGIN]
//                  [--verify-image x,y,z --verify-tracker x,y,z ...] [--json]
// trident register --trace TRACE.csv --volume DICOM_DIR [--image-points A.csv --tracker-points B.csv] ...
//   Registers through the site's registration method (registration.methods; default fiducial_registration,
//   or the first method that takes a trace with --trace), the volume through the site's volume_source.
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
#include "trident/kernel/session.hpp"
#include "trident/registration/paired.hpp"
#include "trident/registration/point_io.hpp"
#include "trident/registration/result_json.hpp"

namespace trident::cli {
namespace {

namespace reg = registration;
using nlohmann::json;

struct Options {
    std::string image, tracker, tool, reference, tip, tool_file, site, method, trace, volume;
    igt::TouchOptions touch;
    std::vector<std::string> targets, verify_image, verify_tracker;
    std::optional<double> fle_mm, outlier_factor;
    bool ordered = false, json = false, find_correspondence = false;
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

std::vector<FramedPoint> framed(const std::vector<Eigen::Vector3d>& points, const std::string& frame) {
    std::vector<FramedPoint> out;
    for (const auto& p : points) out.push_back({frame, p});
    return out;
}

std::string point(const Eigen::Vector3d& p) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(3) << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
    return s.str();
}

// The method's parameters given on the command line (the fiducial method's keys).
std::string overrides(const Options& opt) {
    json j = json::object();
    if (opt.fle_mm) j["fle_mm"] = *opt.fle_mm;
    if (opt.outlier_factor) j["outlier_factor"] = *opt.outlier_factor;
    return j.dump();
}

std::string describe(const RegistrationResult& r, const json& report, const std::string& plugin,
                     const std::vector<Eigen::Vector3d>& targets, const std::vector<reg::LandmarkCheck>& checks,
                     const std::vector<igt::Touch>& touches, const RegistrationLimits& limits) {
    std::ostringstream o;
    o << std::fixed << std::setprecision(3);
    for (std::size_t i = 0; i < touches.size(); ++i) {
        o << "  touch " << i + 1 << ": " << touches[i].frames << " frames, RMS " << touches[i].rms_mm << " mm ("
          << touches[i].source << (touches[i].merged > 1 ? ", " + std::to_string(touches[i].merged) + " touches merged" : "")
          << ")\n";
    }
    o << "registration " << r.moving_to_fixed.describe() << " by " << plugin << " (" << r.method << "): ";
    if (r.fre_mm.empty()) {
        o << r.points_used << " points used\n";
    } else {
        o << r.points_used << " of " << r.fre_mm.size() << " fiducials used\n";
    }
    const auto& m = r.moving_to_fixed.matrix().matrix();
    for (int row = 0; row < 3; ++row) {
        o << "  [" << std::setw(9) << m(row, 0) << " " << std::setw(9) << m(row, 1) << " " << std::setw(9) << m(row, 2)
          << " | " << std::setw(10) << m(row, 3) << "]\n";
    }
    for (std::size_t i = 0; i < r.fre_mm.size(); ++i) {
        o << "  fiducial " << i + 1;
        if (i < r.correspondence.size() && r.correspondence[i] >= 0) {
            o << " (tracker point " << r.correspondence[i] + 1 << "): FRE " << r.fre_mm[i] << " mm\n";
            continue;
        }
        const auto x = std::find_if(r.excluded.begin(), r.excluded.end(),
                                    [&](const ExcludedPoint& e) { return e.fixed_index == static_cast<int>(i); });
        if (x != r.excluded.end() && x->moving_index >= 0) {
            o << ": excluded, an outlier " << x->error_mm << " mm off (tracker point " << x->moving_index + 1 << ")\n";
        } else {
            o << ": missing, no tracker point matches it\n";
        }
    }
    for (int j : r.extra_moving) o << "  tracker point " << j + 1 << ": matches no fiducial, left out\n";
    if (const auto b = report.find("before_exclusion"); b != report.end() && b->is_object()) {
        o << "  before excluding the outliers: FRE RMS " << b->at("fre_rms_mm").get<double>() << " mm over "
          << b->at("fiducials").get<int>() << " fiducials; excluding them moved the registration by "
          << b->at("translation_change_mm").get<double>() << " mm and " << b->at("rotation_change_deg").get<double>()
          << " deg\n";
    }
    if (r.surface_rms_mm) {
        o << "  surface RMS " << *r.surface_rms_mm << " mm (limit " << limits.max_fre_mm << "), " << r.points_used
          << " trace points used, " << r.points_rejected << " rejected\n";
    } else {
        o << "  FRE RMS " << r.fre_rms_mm << " mm (limit " << limits.max_fre_mm << ", any one fiducial "
          << limits.max_fiducial_error_mm << ")\n";
    }
    for (std::size_t i = 0; i < targets.size() && i < r.predicted_tre_mm.size(); ++i) {
        o << "  target " << i + 1 << " " << point(targets[i]) << ": predicted TRE " << r.predicted_tre_mm[i]
          << " mm\n";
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
    auto* cmd = app.add_subcommand("register",
                                   "Patient registration (reference -> image) through the site's registration method: "
                                   "fiducials, or a trace of the teeth");
    cmd->add_option("--image-points", opt->image,
                    "CSV of the fiducials in the image, one \"x,y,z\" (mm) a line (with --trace: the coarse landmarks)");
    cmd->add_option("--tracker-points", opt->tracker,
                    "CSV of the fiducials measured in the reference template frame (any order, extra or missing "
                    "points allowed), or a PLUS sequence file of a pointer touching them");
    cmd->add_option("--trace", opt->trace, "CSV of points traced on the teeth in the reference frame (trace registration)")
        ->check(CLI::ExistingFile);
    cmd->add_option("--volume", opt->volume, "With --trace: the CBCT (DICOM folder) the trace is matched to");
    cmd->add_option("--method", opt->method, "Registration plugin to use (one the site offers; default: the site's first)");
    cmd->add_option("--target", opt->targets,
                    "Implant site x,y,z (image frame, mm) where the error is predicted; repeatable (--target=-1,2,3 for negatives)");
    cmd->add_option("--fle", opt->fle_mm, "Fiducial method: RMS fiducial localisation error of a pair, mm (default 0.25)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--outlier-factor", opt->outlier_factor,
                    "Fiducial method: exclude a fiducial whose leave-one-out residual exceeds this many expected errors "
                    "(default 3)")
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--ordered", opt->ordered,
                  "The tracker points are in the image fiducials' order: pair them as given, refuse when they do not fit");
    cmd->add_flag("--find-correspondence", opt->find_correspondence,
                  "Pair the points by their mutual distances (the default; kept for older scripts)");
    cmd->add_option("--site", opt->site,
                    "Site file: its registration methods and limits (max_fre_mm, max_fiducial_error_mm, "
                    "max_verification_error_mm) and its volume source")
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
        if (opt->find_correspondence && opt->ordered) {
            throw ConfigError("--ordered", "--ordered and --find-correspondence contradict each other");
        }
        if (opt->image.empty() != opt->tracker.empty()) {
            throw ConfigError(opt->image.empty() ? "--image-points" : "--tracker-points",
                              "--image-points and --tracker-points go together");
        }
        if (opt->trace.empty() && opt->image.empty()) {
            throw ConfigError("--image-points", "give the fiducials (--image-points and --tracker-points) or a --trace");
        }
        if (!opt->trace.empty() && opt->volume.empty()) {
            throw ConfigError("--volume", "a --trace is matched to the CBCT's teeth: give --volume DICOM_DIR");
        }
        if (opt->trace.empty() && !opt->volume.empty()) throw ConfigError("--volume", "--volume goes with --trace");
        kernel::Session session(opt->site.empty() ? kernel::defaultSite() : kernel::loadSiteConfig(opt->site));
        const auto& roles = session.roles();
        const auto limits = roles.registrationLimits();
        // --method, else with --trace the first offered method that takes a trace, else the site's default.
        const std::string plugin = !opt->method.empty() ? opt->method
                                   : !opt->trace.empty() ? roles.registrationMethodFor("trace", "--trace")
                                                         : roles.defaultRegistrationMethod();
        const auto method = roles.registration(plugin, overrides(*opt));

        RegistrationInput input;
        input.limits = limits;
        input.ordered = opt->ordered;
        std::vector<igt::Touch> touches;
        if (!opt->image.empty()) {
            input.fixed = framed(reg::readPointsCsv(opt->image), frames::kImage);
            const auto ext = std::filesystem::path(opt->tracker).extension().string();
            if (ext == ".mha" || ext == ".mhd") {
                input.moving = framed(touchesOf(*opt, touches), frames::kReference);
            } else {
                const std::pair<const char*, const std::string*> sequence_only[] = {
                    {"--tool", &opt->tool}, {"--reference", &opt->reference}, {"--tip", &opt->tip}, {"--tool-file", &opt->tool_file}};
                for (const auto& [flag, value] : sequence_only) {
                    if (!value->empty())
                        throw ConfigError(flag, std::string("only a PLUS sequence file (.mha/.mhd) takes ") + flag);
                }
                input.moving = framed(reg::readPointsCsv(opt->tracker), frames::kReference);
            }
        }
        Volume volume;
        if (!opt->trace.empty()) {
            input.trace = framed(reg::readPointsCsv(opt->trace), frames::kReference);
            volume = roles.volumeSource()->load(opt->volume);
            input.volume = &volume;
        }
        std::vector<Eigen::Vector3d> targets;
        for (std::size_t i = 0; i < opt->targets.size(); ++i) {
            targets.push_back(reg::parsePoint(opt->targets[i], "--target " + std::to_string(i + 1)));
        }
        input.targets = framed(targets, frames::kImage);
        if (opt->verify_image.size() != opt->verify_tracker.size()) {
            throw ConfigError("--verify-tracker", "each --verify-image needs its --verify-tracker: " +
                                                      std::to_string(opt->verify_image.size()) + " and " +
                                                      std::to_string(opt->verify_tracker.size()) + " given");
        }
        json touches_json = json::array();
        for (const auto& t : touches) {
            touches_json.push_back({{"point", {t.point.x(), t.point.y(), t.point.z()}}, {"frames", t.frames},
                                    {"rms_mm", t.rms_mm}, {"begin_s", t.begin_s}, {"end_s", t.end_s}, {"source", t.source},
                                    {"merged", t.merged}});
        }

        const auto result = method->registerPoints(input);
        auto j = kernel::registrationJson(result, plugin);
        if (!touches.empty()) j["touches"] = touches_json;
        if (!result.accepted) {
            if (opt->json) std::cout << j.dump(2) << "\n";
            std::cerr << "trident: registration refused: " << result.message << "\n";
            return kBadInput;
        }
        std::vector<reg::LandmarkCheck> checks;
        for (std::size_t i = 0; i < opt->verify_image.size(); ++i) {
            const std::string n = std::to_string(i + 1);
            checks.push_back(reg::checkLandmark(result.moving_to_fixed, reg::parsePoint(opt->verify_image[i], "--verify-image " + n),
                                                reg::parsePoint(opt->verify_tracker[i], "--verify-tracker " + n),
                                                limits.max_verification_error_mm));
        }
        const auto alarm = std::find_if(checks.begin(), checks.end(), [](const reg::LandmarkCheck& c) { return c.alarm; });
        if (opt->json) {
            j["verification"] = json::array();
            for (const auto& c : checks) j["verification"].push_back(reg::toJson(c));
            if (alarm != checks.end()) {
                j["accepted"] = false;
                j["reason"] = "verification";
            }
            std::cout << j.dump(2) << "\n";
        } else {
            std::cout << describe(result, j, plugin, targets, checks, touches, limits);
        }
        if (alarm != checks.end()) {
            std::cerr << "trident: registration verification ALARM: landmark " << (alarm - checks.begin()) + 1 << " lies "
                      << reg::formatNumber(alarm->distance_mm) << " mm from where the registration puts it (limit "
                      << reg::formatNumber(alarm->limit_mm)
                      << " mm, registration.max_verification_error_mm): do not use this registration; register again\n";
            return kBadInput;
        }
        return kOk;
    };
}

}  // namespace trident::cli
