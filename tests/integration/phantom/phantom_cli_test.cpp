// trident simulate phantom: files written, JSON summary, and refusals.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../../unit/test_files.hpp"
#include "../cli_run.hpp"
#include "trident/phantom/phantom.hpp"

namespace {

using trident::test::run;
using trident::test::runStdout;

TEST(PhantomCli, WritesTheSeriesAndTheTruth) {
    const trident::test::TempDir dir;
    const auto r = runStdout("simulate phantom --out " + dir.path().string() + " --seed 4 --voxel 1.0 --json");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    const auto truth = trident::phantom::readTruthFile(dir.path() / "truth.json");
    EXPECT_EQ(j.at("series_uid"), truth.series_uid);
    EXPECT_EQ(j.at("fiducials"), 8);
    std::size_t n = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir.path() / "dicom")) n += e.path().extension() == ".dcm";
    EXPECT_EQ(static_cast<int>(n), j.at("slices").get<int>());
    EXPECT_EQ(j.at("dims")[2], j.at("slices"));
    // The same seed gives the same truth as the library.
    const auto p = trident::phantom::generateJawPhantom({.seed = 4, .voxel_mm = 1.0, .noise_hu = 20.0});
    EXPECT_EQ(truth.series_uid, p.truth.series_uid);
    EXPECT_NEAR(truth.site46_bone_height_mm, p.truth.site46_bone_height_mm, 1e-12);
}

TEST(PhantomCli, TextSummaryAndHelp) {
    const trident::test::TempDir dir;
    const auto r = run("simulate phantom --out " + dir.path().string() + " --voxel 2");
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("bone height at 46"), std::string::npos) << r.out;
    const auto h = run("simulate phantom --help");
    EXPECT_EQ(h.code, 0);
    EXPECT_NE(h.out.find("--voxel"), std::string::npos) << h.out;
}

TEST(PhantomCli, BadInputExitsWith2) {
    const trident::test::TempDir dir;
    auto r = run("simulate phantom --out " + dir.path().string() + " --voxel 0.01");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("voxel_mm"), std::string::npos) << r.out;
    r = run("simulate phantom --voxel 1");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "dicom"));
}

}  // namespace
