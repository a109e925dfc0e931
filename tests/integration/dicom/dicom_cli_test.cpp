// trident dicom info: text, JSON and exit codes, on the real gantry-tilt head CT and on bad input;
// and the dicom_cbct_loader plugin as the registry sees it.
// GCC 12 warns falsely on `"literal" + std::string` at -O3 (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../../unit/dicom/dicom_writer.hpp"
#include "../cli_run.hpp"
#include "trident/kernel/plugin_registry.hpp"
#include "trident/sdk/errors.hpp"

namespace fs = std::filesystem;
using trident::test::run;
using trident::test::runStdout;

namespace {
const fs::path kData = fs::path(TRIDENT_DATA_DIR) / "ct-head-gantry-tilt";
}

TEST(DicomCli, HelpAndUsage) {
    EXPECT_EQ(run("dicom --help").code, 0);
    const auto r = run("dicom info --help");
    EXPECT_EQ(r.code, 0);
    EXPECT_NE(r.out.find("--json"), std::string::npos);
    EXPECT_EQ(run("dicom info").code, 2);  // PATH is required
}

TEST(DicomCli, InfoJsonOnTheGantryTiltSeries) {
    if (!fs::exists(kData)) GTEST_SKIP() << "real data absent: " << kData;
    const auto r = runStdout("dicom info " + kData.string() + " --json");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["series"].size(), 1u);
    const auto& s = j["series"][0];
    EXPECT_EQ(s["modality"], "CT");
    EXPECT_EQ(s["manufacturer"], "GE MEDICAL SYSTEMS");
    EXPECT_EQ(s["slices"], 28);
    EXPECT_EQ(s["resampled"], true);
    EXPECT_EQ(s["loadable"], true);
    EXPECT_NEAR(s["gantry_tilt_deg"].get<double>(), 18.5, 0.05);  // the files' GantryDetectorTilt
    EXPECT_NEAR(s["slice_gap_mm"]["min"].get<double>(), 1.08, 0.01);
    EXPECT_NEAR(s["slice_gap_mm"]["max"].get<double>(), 6.99, 0.01);
    EXPECT_EQ(s["spacing_mm"].size(), 3u);
    EXPECT_EQ(s["direction"].size(), 3u);
    EXPECT_LT(s["hu_range"][0].get<double>(), s["hu_range"][1].get<double>());
    std::string warnings = s["warnings"].dump();
    EXPECT_NE(warnings.find("gantry tilt"), std::string::npos) << warnings;
    EXPECT_NE(warnings.find("resampled onto a regular grid"), std::string::npos) << warnings;
    EXPECT_FALSE(s["study_uid"].get<std::string>().empty());
    EXPECT_FALSE(s["series_uid"].get<std::string>().empty());

    const auto text = run("dicom info " + kData.string());
    EXPECT_EQ(text.code, 0);
    EXPECT_NE(text.out.find("(resampled)"), std::string::npos) << text.out;

    const auto strict = runStdout("dicom info " + kData.string() + " --json --no-resample");
    ASSERT_EQ(strict.code, 0);
    const auto js = nlohmann::json::parse(strict.out);
    EXPECT_EQ(js["series"][0]["loadable"], false);
    EXPECT_NE(js["series"][0]["refusal"].get<std::string>().find("gantry tilt"), std::string::npos);
}

TEST(DicomCli, JitterWithinTheStoredDigitsIsReadAsARegularGrid) {
    // 20 oblique slices exactly 7 mm apart, ImagePositionPatient written to 4 significant digits: the gaps
    // and the drift off the normal that the rounding makes are no reason to resample.
    const fs::path dir = fs::temp_directory_path() / ("trident_dicom_cli_jitter_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(8.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
    for (int k = 0; k < 20; ++k) {
        trident::test::SliceSpec s;
        s.row = rot.col(0);
        s.col = rot.col(1);
        s.position = Eigen::Vector3d(-120.3, -131.7, -66.2) + 7.0 * k * rot.col(2);
        s.rows = s.cols = 64;
        s.row_spacing = s.col_spacing = 3.75;
        s.instance = k + 1;
        s.position_format = "%.4g";
        trident::test::writeSlice(dir / ("IM" + std::to_string(k) + ".dcm"), s, trident::test::linearField);
    }
    const auto r = runStdout("dicom info " + dir.string() + " --json");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto s = nlohmann::json::parse(r.out)["series"].at(0);
    EXPECT_EQ(s["resampled"], false);
    EXPECT_EQ(s["dims"], nlohmann::json({64, 64, 20}));
    EXPECT_NEAR(s["spacing_mm"][2].get<double>(), 7.0, 0.002);
    const auto& g = s["regular_grid"];
    EXPECT_LE(g["departure_mm"]["normal"].get<double>(), g["tolerance_mm"]["normal"].get<double>()) << g.dump();
    EXPECT_LE(g["departure_mm"]["in_plane"].get<double>(), g["tolerance_mm"]["in_plane"].get<double>()) << g.dump();
    EXPECT_GT(g["departure_mm"]["in_plane"].get<double>(), 0.01) << g.dump();

    const auto text = run("dicom info " + dir.string());
    EXPECT_EQ(text.code, 0);
    EXPECT_EQ(text.out.find("(resampled)"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("dims 64x64x20"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("fitted to the positions"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("original voxels, not resampled"), std::string::npos) << text.out;
    fs::remove_all(dir);
}

TEST(DicomCli, BadInputExitsTwo) {
    const auto missing = run("dicom info /nonexistent/folder");
    EXPECT_EQ(missing.code, 2) << missing.out;
    EXPECT_NE(missing.out.find("/nonexistent/folder"), std::string::npos) << missing.out;
    const fs::path dir = fs::temp_directory_path() / ("trident_dicom_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / "readme.txt") << "no images here\n";
    const auto empty = run("dicom info " + dir.string());
    EXPECT_EQ(empty.code, 2) << empty.out;
    EXPECT_NE(empty.out.find("no DICOM image series"), std::string::npos) << empty.out;
    fs::remove_all(dir);
}

TEST(DicomCli, PluginIsAVolumeSource) {
    const auto r = runStdout("plugins --json");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    bool found = false;
    for (const auto& p : j["plugins"]) {
        if (p.value("name", "") != "dicom_cbct_loader") continue;
        found = true;
        EXPECT_NE(p.dump().find("volume_source"), std::string::npos) << p.dump();
    }
    EXPECT_TRUE(found) << r.out;
}

TEST(DicomPlugin, LoadsThroughTheRegistry) {
    if (!fs::exists(kData)) GTEST_SKIP() << "real data absent: " << kData;
    trident::kernel::PluginRegistry registry;
    registry.scan({TRIDENT_PLUGIN_DIR});
    const auto source = registry.createVolumeSource("dicom_cbct_loader");
    ASSERT_TRUE(source);
    trident::PluginConfig config;
    config.params_json = R"({"resample": false})";
    config.source = "test";
    config.pointer = "/volume/params";
    source->configure(config);
    EXPECT_THROW((void)source->load(kData), trident::ConfigError);  // tilted: refused without resampling
    config.params_json = R"({"slice_spacing_mm": 2.0})";
    source->configure(config);
    const auto v = source->load(kData);
    EXPECT_NEAR(v.spacing.z(), 2.0, 0.05);
    EXPECT_EQ(v.voxels.size(), static_cast<std::size_t>(v.dims.prod()));
    EXPECT_EQ(v.modality, "CT");
    config.params_json = R"({"unknown": 1})";
    EXPECT_THROW(source->configure(config), trident::ConfigError);
}
