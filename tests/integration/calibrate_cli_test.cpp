// trident calibrate pivot on the real NDI recording and on refused input.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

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
