// trident calibrate pivot on the real NDI recording and on refused input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "trident/instrument_calibration/instrument_file.hpp"
#include "trident/instrument_calibration/pivot_simulator.hpp"

#include "../unit/test_files.hpp"
#include "cli_run.hpp"

using trident::test::run;
using trident::test::runStdout;

TEST(CalibrateCli, PivotOnTheNdiRecordingRobustRemovesOutliers) {
    const std::filesystem::path data = std::filesystem::path(TRIDENT_DATA_DIR) / "ndi-pivot-recording";
    if (!std::filesystem::is_directory(data)) GTEST_SKIP() << "real data folder " << data << " is absent";
    const auto alg = runStdout("calibrate pivot " + data.string() + " --method algebraic --json");
    const auto rob = runStdout("calibrate pivot " + data.string() + " --method robust --json --residuals");
    ASSERT_EQ(alg.code, 0) << alg.out;
    ASSERT_EQ(rob.code, 0) << rob.out;
    const auto a = nlohmann::json::parse(alg.out), r = nlohmann::json::parse(rob.out);
    EXPECT_EQ(a.at("samples_used"), 1151);
    EXPECT_EQ(a.at("samples_rejected"), 0);
    EXPECT_GT(r.at("samples_rejected").get<int>(), 0);
    EXPECT_EQ(r.at("samples_used").get<int>() + r.at("samples_rejected").get<int>(), 1151);
    EXPECT_LT(r.at("rms_mm").get<double>(), a.at("rms_mm").get<double>());
    // The tip offsets of both methods agree to about a millimetre on this recording.
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(r.at("tip_offset_mm")[k].get<double>(), a.at("tip_offset_mm")[k].get<double>(), 1.5);
}

TEST(CalibrateCli, RefusedInputExitsWithTwoAndSaysWhy) {
    trident::test::TempDir dir;
    const auto csv = dir.write("poses.csv", "1,0,0,10,0,1,0,20,0,0,1,900,0,0,0,1\n1,0,0,11,0,1,0,20,0,0,1,900,0,0,0,1\n");
    auto r = run("calibrate pivot " + csv.string() + " --method algebraic");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("refused"), std::string::npos) << r.out;
    const auto bad = dir.write("bad.csv", "1,0,0,10,0,1,0,20,0,0,1,nan,0,0,0,1\n");
    r = run("calibrate pivot " + bad.string());
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("bad.csv"), std::string::npos) << r.out;
}

namespace {

// A simulated pivot recording of a drill whose tip is `tip` (tool frame), written as CSV.
std::filesystem::path pivotCsv(trident::test::TempDir& dir, const std::string& name, const Eigen::Vector3d& tip,
                               std::uint64_t seed) {
    trident::instrument_calibration::PivotSimulation s;
    s.tip_mm = tip;
    s.poses = 120;
    s.seed = seed;
    std::string text;
    for (const auto& p : trident::instrument_calibration::simulatePivot(s).poses) {
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) text += std::to_string(p.matrix()(r, c)) + (r == 3 && c == 3 ? "\n" : ",");
    }
    return dir.write(name, text);
}

}  // namespace

TEST(CalibrateCli, AxisAndDrillFromTwoBallDrillsAgainstTheTruth) {
    trident::test::TempDir dir;
    const Eigen::Vector3d base(-8, 5, -140), axis = Eigen::Vector3d(0.1, 0.2, -1).normalized();
    const auto short_csv = pivotCsv(dir, "short.csv", base + 20 * axis, 3);
    const auto long_csv = pivotCsv(dir, "long.csv", base + 32 * axis, 4);
    const auto out = dir.path() / "hp.json";
    const auto r = runStdout("calibrate axis --short " + short_csv.string() + " --short-length 20 --long " +
                             long_csv.string() + " --long-length 32 --mounted-length 26 --out " + out.string() +
                             " --json");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto model = trident::instrument_calibration::loadInstrumentFile(out);
    EXPECT_LT((model.tip_mm - (base + 26 * axis)).norm(), 0.1);  // eq. 18 at l3 = 26 mm
    EXPECT_LT(std::acos(std::min(1.0, model.axis.dot(axis))) * 180.0 / M_PI, 1.0);
    const auto d = runStdout("calibrate drill --short " + short_csv.string() + " --short-length 20 --long " +
                             long_csv.string() + " --long-length 32 --model-short 0 0 20 --model-long 0 0 32 --out " +
                             (dir.path() / "drill.json").string() + " --json");
    ASSERT_EQ(d.code, 0) << d.out;
    EXPECT_LT(nlohmann::json::parse(d.out).at("drill").at("fre_mm").get<double>(), 0.1);
    // The three-ball method needs both the recording and the model point of the bending drill.
    EXPECT_EQ(run("calibrate drill --short " + short_csv.string() + " --short-length 20 --long " + long_csv.string() +
                  " --long-length 32 --model-short 0 0 20 --model-long 0 0 32 --bend " + long_csv.string() +
                  " --out x.json")
                  .code,
              2);
}
