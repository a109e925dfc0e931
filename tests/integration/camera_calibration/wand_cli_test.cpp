// trident simulate calibration --target wand + trident calibrate cameras --wand + trident bench accuracy
// --calibration, end to end through the CLI, against the simulator's truth; refusals and bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>

#include "../cli_run.hpp"
#include "trident/camera/calibration_file.hpp"
#include "trident/config/json_reader.hpp"

namespace fs = std::filesystem;
using trident::test::run;
using trident::test::runStdout;

namespace {

fs::path tempDir(const std::string& name) {
    const auto d = fs::temp_directory_path() / ("trident_wand_cli_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(d);
    return d;
}

double angleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / 3.14159265358979323846;
}

}  // namespace

// Rendered wand frames, calibrated with the true intrinsics standing in for a prior per-camera
// calibration (so the test isolates what the wand determines: the extrinsics), then the simulated
// accuracy study tracked with the true and with the calibrated rig.
TEST(WandCli, CalibratesAndTracksNearlyAsWellAsTheTrueRig) {
    const auto dir = tempDir("wand");
    auto r = run("simulate calibration --target wand --views 40 --seed 3 --out " + dir.string());
    ASSERT_EQ(r.code, 0) << r.out;
    for (const char* f : {"000000_left.png", "000039_right.png", "wand.json", "truth_calibration.json",
                          "truth_wand_poses.json"})
        ASSERT_TRUE(fs::exists(dir / f)) << f;
    const auto cal = dir / "cal.json";
    const std::string args = "calibrate cameras --frames " + dir.string() + " --wand " + (dir / "wand.json").string() +
                             " --intrinsics " + (dir / "truth_calibration.json").string() + " --out " + cal.string();
    r = runStdout(args + " --json");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = trident::config::parseJson(r.out, "stdout");
    const auto& rep = j.at("report");
    EXPECT_GE(rep.at("frames_used").get<int>(), 38);
    EXPECT_LT(rep.at("ba_rms_px").get<double>(), 0.1);
    EXPECT_LT(rep.at("wand_length_error_mm").at("worst").get<double>(), 0.05);
    const auto truth = trident::camera::loadCalibration(dir / "truth_calibration.json");
    const auto got = trident::camera::loadCalibration(cal);
    double rot = 0, centre = 0;
    for (const auto& t : truth.cameras) {
        rot = std::max(rot, angleDeg(t.R(), got.at(t.name()).R()));
        centre = std::max(centre, (t.center() - got.at(t.name()).center()).norm());
    }
    std::printf("wand CLI: rotation error %.4f deg, centre error %.3f mm, wand length error mean %.4f worst %.4f mm\n",
                rot, centre, rep.at("wand_length_error_mm").at("mean").get<double>(),
                rep.at("wand_length_error_mm").at("worst").get<double>());
    // The unit test's limits (wand_test.cpp: ~10x the measured errors of the rendered centroid noise).
    EXPECT_LT(rot, 0.002);
    EXPECT_LT(centre, 0.03);

    r = runStdout(args);
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("wand length error"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("middle: RMS"), std::string::npos) << r.out;

#ifdef TRIDENT_UNDER_SANITIZERS
    fs::remove_all(dir);
    GTEST_SKIP() << "bench accuracy renders ~150 full frames; too slow under the sanitizers (run in Release)";
#endif
    r = runStdout("bench accuracy --frames 20 --seed 2 --json --calibration " + cal.string());
    ASSERT_EQ(r.code, 0) << r.out;
    const auto b = trident::config::parseJson(r.out, "stdout");
    const double true_rms = b.at("true_rig").at("rms_mm").get<double>();
    const double cal_rms = b.at("calibrated").at("rms_mm").get<double>();
    const double true_dist = b.at("true_rig").at("distance_rms_mm").get<double>();
    const double cal_dist = b.at("calibrated").at("distance_rms_mm").get<double>();
    std::printf("bench accuracy: marker RMS true rig %.4f mm, calibrated %.4f mm; distance RMS %.4f / %.4f mm; "
                "tip RMS %.4f / %.4f mm\n",
                true_rms, cal_rms, true_dist, cal_dist, b.at("true_rig").at("tip_rms_mm").get<double>(),
                b.at("calibrated").at("tip_rms_mm").get<double>());
    EXPECT_EQ(b.at("calibrated").at("points").get<int>(), b.at("true_rig").at("points").get<int>());
    // The stated bound (docs/accuracy.md): tracking with the wand-calibrated rig adds less than 0.02 mm
    // to the marker RMS and 0.01 mm to the inter-marker distance RMS of the true rig (measured: +0.0001
    // mm on ~0.006 mm). The extrinsic errors above (~0.0001 deg, ~0.002 mm) move a point at 1380 mm by
    // ~0.01 mm at most, and mostly as a common shift, which the distances do not see.
    EXPECT_LT(cal_rms, true_rms + 0.02);
    EXPECT_LT(cal_dist, true_dist + 0.01);

    fs::remove_all(dir);
}

TEST(WandCli, RefusalsAndBadInput) {
    const auto dir = tempDir("few");
    ASSERT_EQ(run("simulate calibration --target wand --views 8 --seed 2 --out " + dir.string()).code, 0);
    const std::string base = "calibrate cameras --frames " + dir.string() + " --wand " + (dir / "wand.json").string() +
                             " --out " + (dir / "cal.json").string();
    // No intrinsics: says what to give.
    auto r = run(base);
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("--intrinsics"), std::string::npos) << r.out;
    // Too few frames.
    r = run(base + " --focal-px 2909");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("calibration refused: camera "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("at least 20 are needed"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir / "cal.json"));
    // A bad wand file names the field.
    std::ofstream(dir / "bad_wand.json") << R"({"leds_mm": [0, 125, 250]})";
    r = run("calibrate cameras --frames " + dir.string() + " --wand " + (dir / "bad_wand.json").string() +
            " --focal-px 2909 --out " + (dir / "cal.json").string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("leds_mm"), std::string::npos) << r.out;
    // Intrinsics of a rig without the frames' cameras.
    std::ofstream(dir / "two.json")
        << R"({"world": "middle", "cameras": [{"name": "middle", "image_size": [2048, 1088], "K": [2909, 0, 1023.5, 0, 2909, 543.5, 0, 0, 1], "dist": [0, 0, 0, 0, 0], "R": [1, 0, 0, 0, 1, 0, 0, 0, 1], "t": [0, 0, 0]}, {"name": "right", "image_size": [2048, 1088], "K": [2909, 0, 1023.5, 0, 2909, 543.5, 0, 0, 1], "dist": [0, 0, 0, 0, 0], "R": [1, 0, 0, 0, 1, 0, 0, 0, 1], "t": [-250, 0, 0]}]})";
    r = run(base + " --intrinsics " + (dir / "two.json").string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("no camera \"left\""), std::string::npos) << r.out;
    // bench accuracy with a calibration that lacks a camera.
    r = run("bench accuracy --frames 10 --calibration " + (dir / "two.json").string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("no camera \"left\""), std::string::npos) << r.out;
    fs::remove_all(dir);
}
