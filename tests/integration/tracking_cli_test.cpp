// trident simulate frames | track | bench: outputs against the simulation's ground truth.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../unit/test_files.hpp"
#include "cli_run.hpp"

using trident::test::run;
using trident::test::runStdout;
using nlohmann::json;

namespace {

std::vector<json> jsonLines(const std::string& text) {
    std::vector<json> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        if (!line.empty()) out.push_back(json::parse(line));
    }
    return out;
}

}  // namespace

TEST(TrackCli, TracksSimulatedFramesToTheirTruth) {
    trident::test::TempDir dir;
    const auto d = dir.path().string();
    ASSERT_EQ(run("simulate frames --out " + d + " --frames 4 --seed 3").code, 0);
    const auto r = runStdout("track --json --calibration " + d + "/calibration.json --frames " + d + " --tool " + d +
                             "/tools/handpiece.json --tool " + d + "/tools/reference.json");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto lines = jsonLines(r.out);
    ASSERT_EQ(lines.size(), 4u);
    std::ifstream truth_file(dir.path() / "truth.jsonl");
    for (const auto& line : lines) {
        std::string t;
        std::getline(truth_file, t);
        const json truth = json::parse(t);
        EXPECT_EQ(line.at("frame"), truth.at("frame"));
        EXPECT_EQ(line.at("cameras"), json({{"left", "ok"}, {"middle", "ok"}, {"right", "ok"}}));
        for (const auto& cam : {"left", "middle", "right"}) EXPECT_GE(line.at("detections").at(cam).size(), 7u);  // LEDs + accepted reflections
        EXPECT_EQ(line.at("points").size(), 7u);
        ASSERT_EQ(line.at("tools").size(), 2u);
        for (const auto& tool : line.at("tools")) {
            EXPECT_EQ(tool.at("status"), "OK");
            EXPECT_EQ(tool.at("cameras_used").size(), 3u);
            const auto pose = tool.at("pose").get<std::vector<double>>();
            const auto want = truth.at("tools").at(tool.at("name").get<std::string>()).get<std::vector<double>>();
            ASSERT_EQ(pose.size(), 16u);
            for (int k : {3, 7, 11}) EXPECT_NEAR(pose[k], want[k], 0.05) << tool.at("name");
            EXPECT_LT(tool.at("fre_mm").get<double>(), 0.05);
        }
    }
}

TEST(TrackCli, MissingFramesAndBadCalibrationsAreReported) {
    trident::test::TempDir dir;
    const auto d = dir.path().string();
    ASSERT_EQ(run("simulate frames --out " + d + " --frames 2").code, 0);
    std::filesystem::remove(dir.path() / "000001_right.png");
    const std::string tools = " --tool " + d + "/tools/handpiece.json --tool " + d + "/tools/reference.json";
    auto r = runStdout("track --json --calibration " + d + "/calibration.json --frames " + d + tools);
    ASSERT_EQ(r.code, 0) << r.out;
    const auto lines = jsonLines(r.out);
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[1].at("cameras").at("right"), "missing");
    EXPECT_EQ(lines[1].at("tools")[0].at("status"), "DEGRADED");
    EXPECT_NE(lines[1].at("messages").dump().find("000001_right.png: no frame"), std::string::npos);

    std::ifstream in(dir.path() / "calibration.json");
    std::string cal((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    cal.replace(cal.find("1023.5"), 6, "\"NaN\"");
    const auto bad = dir.write("bad_cal.json", cal);
    r = run("track --calibration " + bad.string() + " --frames " + d + tools);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("bad_cal.json: /cameras/0/K/2"), std::string::npos) << r.out;
    r = run("track --calibration " + d + "/calibration.json --frames " + d + "/absent" + tools);
    EXPECT_EQ(r.code, 2);
}

TEST(TrackCli, DesyncRecordedOnDiskIsDesyncOnReplay) {
    trident::test::TempDir dir;
    const auto d = dir.path().string();
    const auto scene = dir.write("scene.json", R"({"faults": {"timestamp_offset_ms": {"left": 5.0}}})");
    ASSERT_EQ(run("simulate frames --out " + d + "/f --frames 3 --scene " + scene.string()).code, 0);
    const std::string args = "track --json --calibration " + d + "/f/calibration.json --frames " + d + "/f --tool " +
                             d + "/f/tools/handpiece.json --tool " + d + "/f/tools/reference.json";
    auto r = runStdout(args);
    ASSERT_EQ(r.code, 0) << r.out;
    for (const auto& line : jsonLines(r.out)) {
        EXPECT_EQ(line.at("cameras"), json({{"left", "desync"}, {"middle", "ok"}, {"right", "ok"}}));
        for (const auto& tool : line.at("tools")) EXPECT_EQ(tool.at("status"), "DEGRADED") << tool.at("name");
    }

    // Played by the frame_folder source in the shell, each camera keeps its recorded offset.
    const json site = {{"site", "replay with timing"},
                       {"tracker", {{"plugin", "trinocular_nir_tracker"}, {"params", {{"calibration", d + "/f/calibration.json"}}}}},
                       {"frame_source", {{"plugin", "frame_folder"}, {"params", {{"folder", d + "/f"}, {"rate_hz", 30}, {"loop", true}}}}},
                       {"tools", {d + "/f/tools/handpiece.json", d + "/f/tools/reference.json"}},
                       {"logging", {{"dir", d + "/logs"}}}};
    const auto site_file = dir.write("site.json", site.dump(2));
    const auto shell = runStdout("run " + site_file.string() + " --headless --json --duration 2.5");
    ASSERT_EQ(shell.code, 0) << shell.out;
    const auto status = jsonLines(shell.out);
    ASSERT_FALSE(status.empty()) << shell.out;
    EXPECT_EQ(status.back().at("cameras"), json({{"left", "DESYNC"}, {"middle", "OK"}, {"right", "OK"}})) << shell.out;

    // Without timing.csv the folder holds no evidence of the skew: every camera is taken as in sync.
    std::filesystem::remove(dir.path() / "f" / "timing.csv");
    r = runStdout(args);
    ASSERT_EQ(r.code, 0) << r.out;
    for (const auto& line : jsonLines(r.out)) EXPECT_EQ(line.at("cameras").at("left"), "ok");
}

TEST(BenchCli, TrackingReportsRatiosAgainstItsBaselines) {
    const auto r = runStdout("bench tracking --json --repeat 20");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = json::parse(r.out);
    for (const auto* key : {"scan_floor_ms", "opencv_baseline_ms", "ratio_vs_floor", "speedup_vs_opencv", "hz"})
        EXPECT_GT(j.at(key).get<double>(), 0.0) << key;
    EXPECT_GT(j.at("triplet_ms").at("median").get<double>(), 0.0);
    EXPECT_GE(j.at("triplet_ms").at("p99").get<double>(), j.at("triplet_ms").at("median").get<double>());
    EXPECT_EQ(j.at("mode"), "full");
    EXPECT_DOUBLE_EQ(j.at("tools_ok_fraction").get<double>(), 1.0);
    EXPECT_DOUBLE_EQ(j.at("baseline_tools_ok_fraction").get<double>(), 1.0);
}

TEST(BenchCli, AccuracyIsNearTheBoundAndTheTrapFoolsOnlyBinocular) {
    const auto r = runStdout("bench accuracy --json --frames 40 --seed 2");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = json::parse(r.out);
    EXPECT_GT(j.at("points").get<int>(), 200);
    EXPECT_LT(j.at("rms_mm").get<double>(), 0.05);
    EXPECT_LT(j.at("ratio_to_crlb").get<double>(), 1.15);
    EXPECT_GT(j.at("ratio_to_crlb").get<double>(), 0.85);
    // The bound's points plus those sharing a blob with another LED are all the points.
    EXPECT_EQ(j.at("all_points").at("points").get<int>(),
              j.at("points").get<int>() + j.at("merged_blob_points").at("points").get<int>());
    EXPECT_GE(j.at("all_points").at("worst_mm").get<double>(), j.at("worst_mm").get<double>());
    // Noise falls with the blob's size: the nearest depth band is quieter than the farthest.
    const auto& bands = j.at("centroid_sigma_by_depth");
    ASSERT_EQ(bands.size(), 12u);
    EXPECT_LT(bands.front().at("sigma_px").get<double>(), bands.back().at("sigma_px").get<double>());
    EXPECT_EQ(j.at("mismatches").at("trinocular"), 0);
    EXPECT_GT(j.at("mismatches").at("binocular").get<int>(), 0);
    for (const auto& pair : {"left-middle", "middle-right", "left-right"})
        EXPECT_GT(j.at("pair_rms_mm").at(pair).get<double>(), j.at("rms_mm").get<double>()) << pair;
    for (const auto& cam : {"left", "middle", "right"}) {
        EXPECT_GT(j.at("blocked_camera_rms_mm").at(cam).get<double>(), 0.0);
        EXPECT_DOUBLE_EQ(j.at("blocked_camera_tracked_fraction").at(cam).get<double>(), 1.0) << cam;
    }
    EXPECT_LT(j.at("tip_rms_mm").get<double>(), 0.1);
}
