// The simulated phantom experiment end to end: through the CLI (report files, replayable logs) and
// through the library (the simulation responds to its inputs).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../../integration/cli_run.hpp"
#include "../../integration/experiment/experiment_site.hpp"
#include "trident/experiment/experiment.hpp"

namespace {

namespace fs = std::filesystem;
using trident::experiment::ExperimentConfig;

fs::path tempDir(const std::string& name) {
    const auto dir = fs::temp_directory_path() / ("trident_experiment_" + std::to_string(::getpid())) / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

// A short run: fewer views, poses and frames than the defaults, the same pipeline.
ExperimentConfig quick() {
    ExperimentConfig c;
    c.trials = 2;
    c.board_views = 10;
    c.pivot_poses = 30;
    c.touch_frames = 2;
    c.approach_frames = 20;
    c.drill_frames = 30;
    return c;
}

// Thousands of rendered 2048 x 1088 triplets: minutes in Release, far too long under the sanitizers
// (the libraries it runs are covered there by their own tests).
#ifdef TRIDENT_UNDER_SANITIZERS
#define SKIP_UNDER_SANITIZERS() GTEST_SKIP() << "the whole simulated experiment runs in the Release build only"
#else
#define SKIP_UNDER_SANITIZERS() (void)0
#endif

}  // namespace

TEST(Experiment, CliWritesTheReportAndReplayableLogs) {
    SKIP_UNDER_SANITIZERS();
    const auto dir = tempDir("cli");
    std::ofstream(dir / "config.json") << R"({"trials": 2, "board_views": 10, "pivot_poses": 30, "touch_frames": 2,
        "approach_frames": 20, "drill_frames": 30, "blocked_fraction": 0.3})";
    const auto r = trident::test::runStdout("simulate experiment --quiet --json --config " + (dir / "config.json").string() +
                                            " --out " + (dir / "out").string());
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["trials"].size(), 2u);
    for (const auto& t : j["trials"]) {
        for (const char* k : {"entry_mm", "exit_mm", "angle_deg", "depth_mm"}) ASSERT_TRUE(t[k].is_number()) << k;
        // Guided drilling lands near the plan. This configuration, 10 trials (trident simulate experiment
        // --config with these keys and "trials": 10; the templates as built and the drill bending on):
        // entry 0.233 +- 0.093 mm (worst 0.34), angle 0.86 +- 0.57 deg (worst 1.90). Each trial within
        // mean + 4 sigma.
        EXPECT_LT(t["entry_mm"].get<double>(), 0.61);
        EXPECT_LT(t["angle_deg"].get<double>(), 3.15);
        EXPECT_GT(t["blocked_frames"].get<int>(), 0);
        EXPECT_GT(t["degraded_frames"].get<int>(), 0);  // a blocked camera is reported, never hidden
    }
    for (const char* k : {"entry_mm", "exit_mm", "angle_deg", "depth_mm"}) {
        EXPECT_TRUE(j["summary"][k].contains("mean") && j["summary"][k].contains("std") && j["summary"][k].contains("max"));
    }
    EXPECT_EQ(j["parameters"]["blocked_fraction"], 0.3);
    EXPECT_EQ(j["parameters"]["tremor_mm"], 0.1);
    for (const char* f : {"report.json", "report.csv", "report.html"}) EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
    // The plots: VTK figures written beside the page, or the SVG fallback with its reason.
    std::ifstream report_json(dir / "out" / "report.json");
    const auto report = nlohmann::json::parse(report_json);
    const auto& plots = report.at("plots");
    ASSERT_TRUE(plots.at("renderer") == "vtk" || plots.at("renderer") == "svg") << plots.dump();
    EXPECT_FALSE(plots.at("reason").get<std::string>().empty());
    if (plots.at("renderer") == "vtk") {
        ASSERT_EQ(plots.at("files").size(), 3u);
        for (const auto& f : plots.at("files")) EXPECT_GT(fs::file_size(dir / "out" / f.get<std::string>()), 1000u) << f;
    }
    std::ifstream html(dir / "out" / "report.html");
    const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
    EXPECT_NE(page.find("Table 2"), std::string::npos);
    EXPECT_EQ(page.find("http://"), std::string::npos);
    EXPECT_EQ(page.find("https://"), std::string::npos);
    const auto replay = trident::test::run("replay " + (dir / "out" / "logs" / "trial_01.jsonl").string());
    EXPECT_EQ(replay.code, 0) << replay.out;
    EXPECT_NE(replay.out.find(" 0 differ"), std::string::npos) << replay.out;
}

// Every other source off, so that the one under test dominates.
static ExperimentConfig isolated() {
    auto c = quick();
    c.trials = 3;
    c.operator_on = false;
    c.camera_calibration_ideal = true;
    c.instrument_calibration_ideal = true;
    c.registration_ideal = true;
    c.hole_measurement_sigma_mm = 0.0;
    c.head_motion_mm = 0.0;
    c.head_motion_deg = 0.0;
    c.template_as_built_mm = 0.0;
    c.drill_bending_mm = 0.0;
    return c;
}

TEST(Experiment, DoublingTheCentroidNoiseRaisesTheTrackingLine) {
    SKIP_UNDER_SANITIZERS();
    auto base = isolated();
    auto doubled = base;
    doubled.centroid_noise_scale = 2.0;
    const auto a = trident::experiment::runExperiment(base, {}, {}, &trident::test::experimentRoles());
    const auto b = trident::experiment::runExperiment(doubled, {}, {}, &trident::test::experimentRoles());
    // The lateral errors (entry, and exit across the axis) come from tracking; the depth at the apex is set
    // by where the operator stops, not by the noise.
    const auto lateral = [](const trident::experiment::ExperimentResult& r) {
        double sum = 0;
        for (const auto& t : r.trials) sum += t.entry_mm + t.lateral_exit_mm;
        return sum / static_cast<double>(r.trials.size());
    };
    EXPECT_GT(lateral(b), 1.3 * lateral(a)) << "entry + lateral exit " << lateral(a) << " -> " << lateral(b) << " mm";
}

TEST(Experiment, DoublingTheFiducialLocalisationErrorRaisesTheRegistrationLine) {
    SKIP_UNDER_SANITIZERS();
    auto base = isolated();
    base.registration_ideal = false;
    auto doubled = base;
    doubled.touch_error_mm = 2.0 * base.touch_error_mm;
    const auto a = trident::experiment::runExperiment(base, {}, {}, &trident::test::experimentRoles());
    const auto b = trident::experiment::runExperiment(doubled, {}, {}, &trident::test::experimentRoles());
    double tre_a = 0, tre_b = 0;
    for (const auto& t : a.trials) tre_a += t.true_tre_mm;
    for (const auto& t : b.trials) tre_b += t.true_tre_mm;
    EXPECT_GT(tre_b, 1.5 * tre_a) << "true TRE " << tre_a / 3 << " -> " << tre_b / 3 << " mm";
    EXPECT_GT(b.entry.mean + b.exit.mean, a.entry.mean + a.exit.mean);
}

TEST(Experiment, BadConfigNamesTheField) {
    const auto dir = tempDir("bad");
    std::ofstream(dir / "config.json") << R"({"trials": 2, "tremor_mm": "lots"})";
    const auto r = trident::test::run("simulate experiment --config " + (dir / "config.json").string() + " --out " +
                                      (dir / "out").string());
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("tremor_mm"), std::string::npos) << r.out;
}
