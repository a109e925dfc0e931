// trident calibrate pivot INPUT [--tool NAME [--reference REF]] [--method sphere|algebraic|robust] [--min-spread DEG]
//                         [--residuals] [--json]
//   INPUT (and the recordings of axis/drill): a folder of 4x4 pose files, a CSV of 16 values a row, or a PLUS
//   sequence file (.mha/.mhd) whose tool --tool is read relative to --reference (default: the tracker)
// trident calibrate axis  --short P1 --short-length L1 --long P2 --long-length L2 [--mounted-length L3] --out F
// trident calibrate drill (as axis) --model-short x,y,z --model-long x,y,z [--bend P3 --model-bend x,y,z] --out F
// (trident calibrate cameras: calibrate_cameras_command.cpp)
#include <filesystem>
#include <iomanip>
#include <optional>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "trident/igt/tracking_sequence.hpp"
#include "trident/instrument_calibration/axis.hpp"
#include "trident/instrument_calibration/drill.hpp"
#include "trident/instrument_calibration/instrument_file.hpp"
#include "trident/instrument_calibration/pivot.hpp"
#include "trident/instrument_calibration/pose_io.hpp"
#include "trident/instrument_calibration/refusal.hpp"
#include "trident/instrument_calibration/result_json.hpp"

namespace trident::cli {

namespace {

namespace ic = instrument_calibration;

bool isSequenceFile(const std::string& input) {
    const auto ext = std::filesystem::path(input).extension().string();
    return ext == ".mha" || ext == ".mhd";
}

// The poses of a recording; for a PLUS sequence file, those of `tool` whose status is OK (the summary says how
// many were skipped and why).
struct PoseInput {
    std::vector<ic::PoseSample> samples;
    std::optional<igt::ToolPoseRecording> recording;
};

PoseInput readPoseInput(const std::string& input, const std::string& tool, const std::string& reference) {
    if (!isSequenceFile(input)) {
        if (!reference.empty()) throw ConfigError("--reference", "only a PLUS sequence file (.mha/.mhd) takes --reference");
        return {ic::readPoses(input), std::nullopt};
    }
    if (tool.empty()) throw ConfigError("--tool", "a PLUS sequence file needs --tool NAME (" + input + ")");
    igt::ToolPoseOptions options;
    if (!reference.empty()) options.reference = reference;
    auto recording = igt::readToolPoses(input, tool, options);
    return {recording.samples, std::move(recording)};
}

config::Json inputJson(const igt::ToolPoseRecording& r) {
    return {{"file", r.file.string()}, {"transform", r.transform_name}, {"frames", r.frames},
            {"used", r.samples.size()}, {"skipped", r.skipped}, {"skipped_by_status", r.skipped_by_status}};
}

struct InstrumentOptions {
    std::string short_poses, long_poses, bend_poses, out, name = "handpiece", tool = "handpiece", reference;
    double short_length = 0, long_length = 0, mounted_length = 0;
    std::vector<double> model_short, model_long, model_bend;
    bool json = false;
};

void addInstrumentOptions(CLI::App* cmd, InstrumentOptions& o) {
    cmd->add_option("--short", o.short_poses, "Pivot recording of the short ball drill (pose folder or CSV)")
        ->required();
    cmd->add_option("--short-length", o.short_length, "Effective length l1 of the short ball drill, mm")
        ->required()
        ->check(CLI::PositiveNumber);
    cmd->add_option("--long", o.long_poses, "Pivot recording of the long ball drill")->required();
    cmd->add_option("--long-length", o.long_length, "Effective length l2 of the long ball drill, mm")
        ->required()
        ->check(CLI::PositiveNumber);
    cmd->add_option("--mounted-length", o.mounted_length,
                    "Length l3 of the drill used for surgery: its endpoint by eq. 18 (default: the long drill's tip)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--name", o.name, "Instrument model name");
    cmd->add_option("--tool", o.tool, "Tracked tool that carries the drill (also the tool read from sequence files)");
    cmd->add_option("--reference", o.reference, "With sequence files: poses relative to this tool (default: tracker)");
    cmd->add_option("--out", o.out, "Instrument model file to write (JSON)")->required();
    cmd->add_flag("--json", o.json, "JSON on stdout");
}

ic::PivotResult pivotOf(const std::string& input, const InstrumentOptions& o) {
    ic::PivotOptions options;
    options.method = ic::PivotMethod::ROBUST;
    return ic::calibratePivot(ic::posesOf(readPoseInput(input, o.tool, o.reference).samples), options);
}

Eigen::Vector3d point(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

// Pivots of both drills, the axis (eqs. 14-18), the drill model (eqs. 19-23) when model points are given.
int runInstrument(const InstrumentOptions& o, bool with_drill) {
    try {
        const auto short_pivot = pivotOf(o.short_poses, o);
        const auto long_pivot = pivotOf(o.long_poses, o);
        const auto axis = ic::calibrateAxis(short_pivot, o.short_length, long_pivot, o.long_length);
        std::optional<ic::DrillCalibration> drill;
        config::Json j{{"short_pivot", ic::toJson(short_pivot)},
                       {"long_pivot", ic::toJson(long_pivot)},
                       {"axis", ic::toJson(axis)}};
        if (with_drill) {
            if (!o.bend_poses.empty()) {
                const auto bend_pivot = pivotOf(o.bend_poses, o);
                drill = ic::calibrateDrillThreeBalls(
                    {point(o.model_short), point(o.model_long), point(o.model_bend)},
                    {axis.short_tip_mm, axis.long_tip_mm, bend_pivot.tip_offset_mm});
                j["bend_pivot"] = ic::toJson(bend_pivot);
            } else {
                drill = ic::calibrateDrillTwoBalls(point(o.model_short), point(o.model_long), axis);
            }
            j["drill"] = ic::toJson(*drill);
        }
        const auto model = ic::makeInstrumentModel(o.name, o.tool, axis, drill ? &*drill : nullptr,
                                                   o.mounted_length > 0 ? std::optional(o.mounted_length)
                                                                        : std::nullopt);
        ic::saveInstrumentFile(model, o.out);
        j["instrument"] = ic::toJson(model);
        j["file"] = o.out;
        if (o.json) {
            std::cout << j.dump(2) << "\n";
        } else {
            std::cout << std::fixed << std::setprecision(3) << "short drill: pivot RMS " << short_pivot.rms_mm
                      << " mm (" << short_pivot.samples_rejected << " rejected)\nlong drill: pivot RMS "
                      << long_pivot.rms_mm << " mm (" << long_pivot.samples_rejected
                      << " rejected)\naxis: tip distance " << axis.tip_distance_mm << " mm, length mismatch "
                      << axis.length_mismatch_mm << " mm\n";
            if (drill) std::cout << "drill model: fit RMS " << drill->fre_mm << " mm\n";
            for (const auto& w : axis.warnings) std::cout << "  warning: " << w << "\n";
            std::cout << "wrote " << o.out << "\n";
        }
        return kOk;
    } catch (const ic::CalibrationRefused& e) {
        std::cerr << "trident: calibration refused: " << e.what() << "\n";
        return kBadInput;
    }
}

}  // namespace

Runner addCalibrateCommand(CLI::App& app) {
    struct Options {
        std::string input, method = "robust", tool, reference;
        double min_spread_deg = 10.0;
        bool residuals = false, json = false;
    };
    auto opt = std::make_shared<Options>();
    auto* cal = app.add_subcommand("calibrate", "Camera and instrument calibrations (paper sections 2.1.1, 2.3)");
    cal->require_subcommand(1);
    auto* pivot = cal->add_subcommand("pivot", "Endpoint (pivot) calibration from tool poses (eqs. 9-13)");
    pivot->add_option("INPUT", opt->input,
                      "Folder of 4x4 pose text files, a CSV of 16 values a row, or a PLUS sequence file (.mha/.mhd)")
        ->required();
    pivot->add_option("--tool", opt->tool, "With a sequence file: the tool whose poses are calibrated");
    pivot->add_option("--reference", opt->reference, "With a sequence file: poses relative to this tool (default: tracker)");
    pivot->add_option("--method", opt->method, "sphere (eqs. 9-12), algebraic, or robust (outlier rejection)")
        ->check(CLI::IsMember({"sphere", "algebraic", "robust"}));
    pivot->add_option("--min-spread", opt->min_spread_deg, "Smallest rotation spread accepted, degrees")
        ->check(CLI::NonNegativeNumber);
    pivot->add_flag("--residuals", opt->residuals, "Per-sample residuals in the JSON");
    pivot->add_flag("--json", opt->json, "JSON on stdout");
    auto axis_opt = std::make_shared<InstrumentOptions>();
    auto* axis = cal->add_subcommand("axis", "Axis calibration from a short and a long ball drill (eqs. 14-18)");
    addInstrumentOptions(axis, *axis_opt);
    auto drill_opt = std::make_shared<InstrumentOptions>();
    auto* drill = cal->add_subcommand("drill", "Drill model calibration: three ball drills, or two and an artificial "
                                               "third point (eqs. 19-23)");
    addInstrumentOptions(drill, *drill_opt);
    drill->add_option("--bend", drill_opt->bend_poses, "Pivot recording of the bending ball drill (three-ball method)");
    drill->add_option("--model-short", drill_opt->model_short, "Short drill endpoint in the drill model, x y z (mm)")
        ->expected(3)->required();
    drill->add_option("--model-long", drill_opt->model_long, "Long drill endpoint in the drill model, x y z (mm)")
        ->expected(3)->required();
    drill->add_option("--model-bend", drill_opt->model_bend, "Bending drill endpoint in the drill model, x y z (mm)")
        ->expected(3);
    auto cameras = addCalibrateCamerasCommand(*cal);
    auto* cameras_app = cal->get_subcommands({}).back();
    return [opt, cameras, cameras_app, axis, axis_opt, drill, drill_opt]() -> int {
        if (cameras_app->parsed()) return cameras();
        if (axis->parsed()) return runInstrument(*axis_opt, false);
        if (drill->parsed()) {
            if (drill_opt->bend_poses.empty() != drill_opt->model_bend.empty())
                throw ConfigError("--bend/--model-bend", "the three-ball method needs both --bend and --model-bend");
            return runInstrument(*drill_opt, true);
        }
        if (!opt->tool.empty() && !isSequenceFile(opt->input))
            throw ConfigError("--tool", "only a PLUS sequence file (.mha/.mhd) takes --tool; " + opt->input + " is not one");
        const auto input = readPoseInput(opt->input, opt->tool, opt->reference);
        const auto& samples = input.samples;
        ic::PivotOptions options;
        options.method = opt->method == "sphere"      ? ic::PivotMethod::SPHERE
                         : opt->method == "algebraic" ? ic::PivotMethod::ALGEBRAIC
                                                      : ic::PivotMethod::ROBUST;
        options.min_rotation_spread_deg = opt->min_spread_deg;
        try {
            const auto result = ic::calibratePivot(ic::posesOf(samples), options);
            auto j = ic::toJson(result, opt->residuals);
            if (input.recording) j["input"] = inputJson(*input.recording);
            if (opt->json) {
                std::cout << j.dump(2) << "\n";
                return kOk;
            }
            const auto v = [](const Eigen::Vector3d& x) {
                std::ostringstream s;
                s << std::fixed << std::setprecision(3) << "[" << x.x() << ", " << x.y() << ", " << x.z() << "]";
                return s.str();
            };
            if (input.recording) std::cout << input.recording->summary() << "\n";
            std::cout << "method " << opt->method << ", " << result.samples_used << " poses used, "
                      << result.samples_rejected << " rejected\n  tip offset (tool) " << v(result.tip_offset_mm)
                      << " mm\n  pivot point (world) " << v(result.pivot_point_mm) << " mm\n  RMS " << std::fixed
                      << std::setprecision(3) << result.rms_mm << " mm, per axis " << v(result.rms_component_mm)
                      << " mm\n";
            for (const auto& w : result.warnings) std::cout << "  warning: " << w << "\n";
            return kOk;
        } catch (const ic::CalibrationRefused& e) {
            std::cerr << "trident: calibration refused: " << e.what() << "\n";
            return kBadInput;
        }
    };
}

}  // namespace trident::cli
