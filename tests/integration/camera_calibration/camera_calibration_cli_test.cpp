// trident simulate calibration + trident calibrate cameras, end to end through the CLI, against the
// simulator's truth; refusals and bad input with their exit codes.
#include <gtest/gtest.h>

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
    const auto d = fs::temp_directory_path() / ("trident_cc_cli_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(d);
    return d;
}

}  // namespace

TEST(CalibrateCamerasCli, SimulatedChessboardRecoversTheTruth) {
    const auto dir = tempDir("chess");
    auto r = run("simulate calibration --target chessboard --views 12 --seed 5 --out " + dir.string());
    ASSERT_EQ(r.code, 0) << r.out;
    ASSERT_TRUE(fs::exists(dir / "000000_left.png"));
    ASSERT_TRUE(fs::exists(dir / "000011_right.png"));
    ASSERT_TRUE(fs::exists(dir / "board.json"));
    ASSERT_TRUE(fs::exists(dir / "truth_calibration.json"));
    const auto cal = dir / "cal.json", yml = dir / "cal.yml";
    r = runStdout("calibrate cameras --frames " + dir.string() + " --board " + (dir / "board.json").string() +
                  " --out " + cal.string() + " --yaml " + yml.string() + " --json");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = trident::config::parseJson(r.out, "stdout");
    EXPECT_EQ(j.at("report").at("views_used").get<int>(), 12);
    EXPECT_LT(j.at("report").at("ba_rms_px").get<double>(), 0.3);
    EXPECT_EQ(j.at("report").at("view_rms_px").at("middle").size(), 12u);
    ASSERT_TRUE(fs::exists(yml));
    const auto truth = trident::camera::loadCalibration(dir / "truth_calibration.json");
    const auto got = trident::camera::loadCalibration(cal);
    for (const auto& t : truth.cameras) {
        const auto& c = got.at(t.name());
        EXPECT_NEAR(c.K()(0, 0) / t.K()(0, 0), 1.0, 0.002) << t.name();
        EXPECT_NEAR(c.K()(0, 2), t.K()(0, 2), 2.0) << t.name();
        EXPECT_LT((c.center() - t.center()).norm(), 0.5) << t.name();
    }
    // The text report names the cameras and the per-view table.
    r = runStdout("calibrate cameras --frames " + dir.string() + " --board " + (dir / "board.json").string() +
                  " --out " + cal.string());
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("per-view RMS"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("middle: RMS"), std::string::npos) << r.out;
    fs::remove_all(dir);
}

TEST(CalibrateCamerasCli, RefusesTooFewViews) {
    const auto dir = tempDir("few");
    ASSERT_EQ(run("simulate calibration --views 3 --seed 2 --out " + dir.string()).code, 0);
    const auto r = run("calibrate cameras --frames " + dir.string() + " --board " + (dir / "board.json").string() +
                       " --out " + (dir / "cal.json").string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("calibration refused: camera left: "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("usable board views, at least 6 are needed"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir / "cal.json"));
    fs::remove_all(dir);
}

TEST(CalibrateCamerasCli, BadBoardFileNamesTheField) {
    const auto dir = tempDir("bad");
    fs::create_directories(dir);
    std::ofstream(dir / "board.json") << R"({"kind": "chessboard", "cols": 9, "rows": 6, "square_mm": -3})";
    std::ofstream(dir / "000000_left.png") << "not a png";
    const auto r = run("calibrate cameras --frames " + dir.string() + " --board " + (dir / "board.json").string() +
                       " --out " + (dir / "cal.json").string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("square_mm"), std::string::npos) << r.out;
    EXPECT_EQ(run("calibrate cameras --help").code, 0);
    EXPECT_EQ(run("simulate calibration --help").code, 0);
    fs::remove_all(dir);
}
