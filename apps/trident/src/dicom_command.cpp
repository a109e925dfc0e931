// trident dicom info PATH [--json] [--series UID] [--no-resample] [--slice-spacing MM] [--headers-only]
#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "trident/dicom/series.hpp"

namespace trident::cli {

Runner addDicomCommand(CLI::App& app) {
    struct Options {
        std::string path, series;
        bool json = false, no_resample = false, headers_only = false;
        double slice_spacing = 0.0;
    };
    auto opt = std::make_shared<Options>();
    auto* dicom = app.add_subcommand("dicom", "What a DICOM folder holds: series, geometry, warnings");
    dicom->require_subcommand(1);
    auto* info = dicom->add_subcommand("info", "Series in a folder (or DICOMDIR, or file): UIDs, geometry, HU range, warnings");
    info->add_option("PATH", opt->path, "Folder (scanned recursively), DICOMDIR or single DICOM file")->required();
    info->add_flag("--json", opt->json, "JSON on stdout");
    info->add_option("--series", opt->series, "Only this SeriesInstanceUID");
    info->add_flag("--no-resample", opt->no_resample, "Report tilted / uneven series as refused instead of resampled");
    info->add_option("--slice-spacing", opt->slice_spacing, "Slice spacing of a resampled grid, mm (default: median gap)")
        ->check(CLI::PositiveNumber);
    info->add_flag("--headers-only", opt->headers_only, "Do not decode pixels (no HU range; faster)");
    return [opt]() -> int {
        dicom::LoadOptions options;
        options.allow_resample = !opt->no_resample;
        options.slice_spacing_mm = opt->slice_spacing;
        options.read_pixels = !opt->headers_only;
        auto result = dicom::scan(opt->path, options);
        if (!opt->series.empty()) {
            std::erase_if(result.series, [&](const dicom::SeriesInfo& s) { return s.series_uid != opt->series; });
            if (result.series.empty()) {
                std::cerr << "trident: " << opt->path << ": no series with SeriesInstanceUID " << opt->series << "\n";
                return kBadInput;
            }
        }
        if (opt->json) {
            auto j = dicom::toJson(result);
            j["path"] = opt->path;
            std::cout << j.dump(2) << "\n";
        } else {
            const auto v = [](const Eigen::Vector3d& x, int p = 3) {
                std::ostringstream s;
                s << std::fixed << std::setprecision(p) << "[" << x.x() << ", " << x.y() << ", " << x.z() << "]";
                return s.str();
            };
            std::cout << result.series.size() << " series, " << result.skipped.size() << " file(s) skipped\n";
            for (const auto& s : result.series) {
                std::cout << "series " << s.series_uid << "\n  " << s.modality << ", " << s.manufacturer << ", \""
                          << s.description << "\", " << s.slices << " image(s), " << s.transfer_syntax << "\n";
                if (s.refusal.empty()) {
                    std::cout << "  dims " << s.dims.x() << "x" << s.dims.y() << "x" << s.dims.z() << ", spacing "
                              << v(s.spacing, 4) << " mm, origin " << v(s.origin) << " mm" << (s.resampled ? " (resampled)" : "")
                              << "\n  direction columns " << v(s.direction.col(0), 4) << " " << v(s.direction.col(1), 4)
                              << " " << v(s.direction.col(2), 4) << "\n  slice gaps " << std::fixed
                              << std::setprecision(3) << s.min_slice_gap_mm << " to " << s.max_slice_gap_mm
                              << " mm, tilt " << std::setprecision(2) << s.gantry_tilt_deg << " deg, HU "
                              << std::setprecision(0) << s.hu_min << " to " << s.hu_max << "\n";
                } else {
                    std::cout << "  not loadable: " << s.refusal << "\n";
                }
                for (const auto& w : s.warnings) std::cout << "  warning: " << w << "\n";
            }
            for (const auto& f : result.skipped) std::cout << "skipped " << f.file.string() << ": " << f.reason << "\n";
        }
        if (result.series.empty()) {
            std::cerr << "trident: " << opt->path << ": no DICOM image series found\n";
            return kBadInput;
        }
        return kOk;
    };
}

}  // namespace trident::cli
