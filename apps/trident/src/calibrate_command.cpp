// trident calibrate pivot INPUT [--method sphere|algebraic|robust] [--min-spread DEG] [--residuals] [--json]
#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "trident/instrument_calibration/pivot.hpp"
#include "trident/instrument_calibration/pose_io.hpp"
#include "trident/instrument_calibration/refusal.hpp"
#include "trident/instrument_calibration/result_json.hpp"

namespace trident::cli {

Runner addCalibrateCommand(CLI::App& app) {
    struct Options {
        std::string input, method = "robust";
        double min_spread_deg = 10.0;
        bool residuals = false, json = false;
    };
    auto opt = std::make_shared<Options>();
    auto* cal = app.add_subcommand("calibrate", "Instrument calibrations (paper section 2.3)");
    cal->require_subcommand(1);
    auto* pivot = cal->add_subcommand("pivot", "Endpoint (pivot) calibration from tool poses (eqs. 9-13)");
    pivot->add_option("INPUT", opt->input, "Folder of 4x4 pose text files, or a CSV of 16 values a row")->required();
    pivot->add_option("--method", opt->method, "sphere (eqs. 9-12), algebraic, or robust (outlier rejection)")
        ->check(CLI::IsMember({"sphere", "algebraic", "robust"}));
    pivot->add_option("--min-spread", opt->min_spread_deg, "Smallest rotation spread accepted, degrees")
        ->check(CLI::NonNegativeNumber);
    pivot->add_flag("--residuals", opt->residuals, "Per-sample residuals in the JSON");
    pivot->add_flag("--json", opt->json, "JSON on stdout");
    return [opt]() -> int {
        namespace ic = instrument_calibration;
        const auto samples = ic::readPoses(opt->input);
        ic::PivotOptions options;
        options.method = opt->method == "sphere"      ? ic::PivotMethod::SPHERE
                         : opt->method == "algebraic" ? ic::PivotMethod::ALGEBRAIC
                                                      : ic::PivotMethod::ROBUST;
        options.min_rotation_spread_deg = opt->min_spread_deg;
        try {
            const auto result = ic::calibratePivot(ic::posesOf(samples), options);
            auto j = ic::toJson(result, opt->residuals);
            if (opt->json) {
                std::cout << j.dump(2) << "\n";
                return kOk;
            }
            const auto v = [](const Eigen::Vector3d& x) {
                std::ostringstream s;
                s << std::fixed << std::setprecision(3) << "[" << x.x() << ", " << x.y() << ", " << x.z() << "]";
                return s.str();
            };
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
