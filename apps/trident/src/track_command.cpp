// trident track --calibration CAL.json --frames DIR --tool T.json [--tool ...] [--mode full|roi] [--json]
#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "json_out.hpp"
#include "trident/camera/calibration_file.hpp"
#include "trident/config/tool_file.hpp"
#include "trident/frame_io/frame_folder.hpp"

namespace trident::cli {

Runner addTrackCommand(CLI::App& app) {
    struct Options {
        std::string calibration, frames, mode = "full";
        std::vector<std::string> tools;
        bool json = false;
    };
    auto opt = std::make_shared<Options>();
    auto* sub = app.add_subcommand("track", "Track recorded frame triplets; one result per frame");
    sub->add_option("--calibration", opt->calibration, "Camera calibration file (JSON)")->required();
    sub->add_option("--frames", opt->frames, "Folder of NNNNNN_<camera>.png triplets")->required();
    sub->add_option("--tool", opt->tools, "Tool definition file (repeatable)")->required();
    sub->add_option("--mode", opt->mode, "Detection: full frame, or ROI around the last poses")
        ->check(CLI::IsMember({"full", "roi"}));
    sub->add_flag("--json", opt->json, "One JSON object per frame on stdout");
    return [opt]() -> int {
        const auto rig = camera::loadCalibration(opt->calibration);
        std::vector<ToolDefinition> tools;
        for (const auto& t : opt->tools) tools.push_back(config::loadToolFile(t));
        tracking::PipelineSettings settings;
        settings.roi_mode = opt->mode == "roi";
        tracking::TrinocularPipeline pipeline(rig, tools, settings);
        std::vector<std::string> names;
        std::map<std::string, std::pair<int, int>> sizes;
        for (const auto& c : rig.cameras) {
            names.push_back(c.name());
            sizes[c.name()] = {c.intrinsics().width, c.intrinsics().height};
        }
        const auto indices = frame_io::listFrameIndices(opt->frames);
        if (indices.empty()) throw ConfigError(opt->frames, "no NNNNNN_<camera>.png frames in this folder");
        const auto timing = frame_io::loadTiming(opt->frames);
        for (const auto index : indices) {
            const auto frames = frame_io::readTriplet(opt->frames, index, names, sizes, timing);
            auto result = pipeline.process(frames);
            result.frame.timestamp.frame_index = index;
            if (opt->json) {
                std::cout << frameJson(result).dump() << "\n";
                continue;
            }
            std::cout << "frame " << std::setw(6) << index << "  cameras:";
            for (const auto& [name, r] : result.cameras) std::cout << " " << name << "=" << toString(r.status);
            std::cout << "  points " << result.points.size();
            for (const auto& t : result.frame.tools) {
                std::cout << "  | " << t.name << " " << toString(t.status);
                if (t.pose) {
                    const Eigen::Vector3d p = t.pose->translation();
                    std::cout << std::fixed << std::setprecision(2) << " at [" << p.x() << ", " << p.y() << ", "
                              << p.z() << "] FRE " << std::setprecision(3) << t.fre_mm.value_or(0.0);
                }
            }
            std::cout << "\n";
            for (const auto& m : result.messages) std::cout << "    " << m << "\n";
        }
        return kOk;
    };
}

}  // namespace trident::cli
