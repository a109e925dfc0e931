// trident simulate phantom --out DIR [--seed S] [--voxel MM] [--noise HU] [--json]
#include <chrono>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "trident/phantom/phantom.hpp"

namespace trident::cli {

Runner addSimulatePhantomCommand(CLI::App& parent) {
    struct Options {
        std::string out;
        phantom::PhantomOptions phantom;
        bool json = false;
    };
    auto opt = std::make_shared<Options>();
    auto* cmd = parent.add_subcommand(
        "phantom", "Write the synthetic CBCT jaw phantom (DICOM CT series, tooth 46 missing, U-type tube) and its truth");
    cmd->add_option("--out", opt->out, "Output folder: DIR/dicom/CT_*.dcm (old *.dcm there are replaced) and DIR/truth.json")
        ->required();
    cmd->add_option("--seed", opt->phantom.seed, "Seed of the noise and the UIDs")->capture_default_str();
    cmd->add_option("--voxel", opt->phantom.voxel_mm, "Isotropic voxel size, mm (0.1 .. 2)")->capture_default_str();
    cmd->add_option("--noise", opt->phantom.noise_hu, "Gaussian noise standard deviation, HU (0 .. 500)")
        ->capture_default_str();
    cmd->add_option("--blur", opt->phantom.blur_mm, "The scanner's Gaussian point spread, sigma in mm (0 .. 2)")
        ->capture_default_str();
    cmd->add_option("--scatter", opt->phantom.scatter_hu, "Scatter: cupping towards the field's centre, HU (0 .. 500)")
        ->capture_default_str();
    cmd->add_flag("--json", opt->json, "JSON summary on stdout");
    return [opt]() -> int {
        const auto t0 = std::chrono::steady_clock::now();
        const auto ph = phantom::generateJawPhantom(opt->phantom);
        const auto t1 = std::chrono::steady_clock::now();
        const std::filesystem::path out(opt->out);
        phantom::writePhantom(ph, out);
        const auto t2 = std::chrono::steady_clock::now();
        const auto& v = ph.volume;
        const auto& t = ph.truth;
        const double gen_s = std::chrono::duration<double>(t1 - t0).count();
        const double write_s = std::chrono::duration<double>(t2 - t1).count();
        if (opt->json) {
            nlohmann::json j{{"dicom_dir", (out / "dicom").string()},
                             {"truth", (out / "truth.json").string()},
                             {"seed", opt->phantom.seed},
                             {"voxel_mm", opt->phantom.voxel_mm},
                             {"noise_hu", opt->phantom.noise_hu},
                             {"blur_mm", opt->phantom.blur_mm},
                             {"scatter_hu", opt->phantom.scatter_hu},
                             {"dims", {v.dims.x(), v.dims.y(), v.dims.z()}},
                             {"origin_mm", {v.origin.x(), v.origin.y(), v.origin.z()}},
                             {"slices", v.dims.z()},
                             {"series_uid", t.series_uid},
                             {"fiducials", t.fiducials_mm.size()},
                             {"site46_bone_height_mm", t.site46_bone_height_mm},
                             {"generate_s", gen_s},
                             {"write_s", write_s}};
            std::cout << j.dump(2) << "\n";
            return kOk;
        }
        std::cout << std::fixed << std::setprecision(2) << "jaw phantom, seed " << opt->phantom.seed << ": "
                  << v.dims.x() << " x " << v.dims.y() << " x " << v.dims.z() << " voxels of " << opt->phantom.voxel_mm
                  << " mm, noise " << opt->phantom.noise_hu << " HU\n  " << v.dims.z() << " slices in "
                  << (out / "dicom").string() << "\n  truth in " << (out / "truth.json").string() << "\n  "
                  << t.fiducials_mm.size() << " beads of " << t.bead_diameter_mm << " mm; bone height at 46 "
                  << t.site46_bone_height_mm << " mm\n  generated in " << gen_s << " s, written in " << write_s
                  << " s\n";
        return kOk;
    };
}

}  // namespace trident::cli
