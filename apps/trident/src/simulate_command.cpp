// trident simulate frames --out DIR [--scene F] [--frames N] [--seed S]
//   writes frame triplets (BRIEF section 4 layout) with timing.csv, calibration.json, tools/*.json and truth.jsonl
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "trident/camera/calibration_file.hpp"
#include "trident/config/tool_file.hpp"
#include "trident/frame_io/frame_folder.hpp"
#include "trident/image_simulation/scene.hpp"

namespace trident::cli {

Runner addSimulateCommand(CLI::App& app) {
    struct Options {
        std::string out, scene;
        int frames = 30;
        std::int64_t seed = -1;
    };
    auto opt = std::make_shared<Options>();
    auto* sim = app.add_subcommand("simulate", "Simulations with known ground truth");
    sim->require_subcommand(1);
    auto* frames = sim->add_subcommand("frames", "Render frame triplets of a scene, with calibration and truth");
    frames->add_option("--out", opt->out, "Output folder")->required();
    frames->add_option("--scene", opt->scene, "Scene file (JSON); default: the BRIEF section 5 scene")
        ->check(CLI::ExistingFile);
    frames->add_option("--frames", opt->frames, "Number of triplets")->check(CLI::Range(1, 100000));
    frames->add_option("--seed", opt->seed, "Random seed (overrides the scene's)")->check(CLI::NonNegativeNumber);
    auto phantom = addSimulatePhantomCommand(*sim);
    auto* phantom_app = sim->get_subcommands({}).back();
    auto calibration = addSimulateCalibrationCommand(*sim);
    auto* calibration_app = sim->get_subcommands({}).back();
    auto experiment = addSimulateExperimentCommand(*sim);
    auto* experiment_app = sim->get_subcommands({}).back();
    return [opt, phantom, phantom_app, calibration, calibration_app, experiment, experiment_app]() -> int {
        if (phantom_app->parsed()) return phantom();
        if (experiment_app->parsed()) return experiment();
        if (calibration_app->parsed()) return calibration();
        image_simulation::Scene scene = opt->scene.empty() ? image_simulation::defaultScene() : image_simulation::loadScene(opt->scene);
        if (opt->seed >= 0) scene.image.seed = static_cast<std::uint64_t>(opt->seed);
        const std::filesystem::path out(opt->out);
        std::filesystem::create_directories(out / "tools");
        camera::saveCalibration(scene.rig, out / "calibration.json");
        for (const auto& t : scene.tools) {
            std::ofstream(out / "tools" / (t.name + ".json")) << config::toJson(t).dump(2) << "\n";
        }
        const image_simulation::ImageSimulator sim(scene.rig, scene.image);
        std::ofstream truth(out / "truth.jsonl");
        for (int i = 0; i < opt->frames; ++i) {
            const auto index = static_cast<std::uint64_t>(i);
            const auto rendered = sim.render(scene.placed(index), index, scene.faults);
            frame_io::writeTriplet(out, rendered.frames);
            truth << image_simulation::truthToJson(rendered.truth) << "\n";
            if ((i + 1) % 10 == 0 || i + 1 == opt->frames)
                std::cerr << "\rrendered " << (i + 1) << "/" << opt->frames << std::flush;
        }
        std::cerr << "\n";
        std::cout << "wrote " << opt->frames << " triplets, timing.csv, calibration.json, tools/ and truth.jsonl to " << out.string()
                  << "\n";
        return kOk;
    };
}

}  // namespace trident::cli
