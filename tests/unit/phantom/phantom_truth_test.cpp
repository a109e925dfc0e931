// Truth and fiducial layout files: round trips and refusals that name the field.
#include <gtest/gtest.h>

#include "../config_error.hpp"
#include "../test_files.hpp"
#include "trident/phantom/phantom.hpp"
#include "trident/sdk/errors.hpp"

namespace {

using namespace trident::phantom;

using trident::test::errorOf;

TEST(PhantomTruth, JsonRoundTripKeepsEveryField) {
    const auto p = generateJawPhantom({.seed = 3, .voxel_mm = 1.0, .noise_hu = 20});
    const trident::test::TempDir dir;
    writeTruthFile(p.truth, dir.path() / "truth.json");
    const PhantomTruth t = readTruthFile(dir.path() / "truth.json");
    EXPECT_EQ(t.series_uid, p.truth.series_uid);
    EXPECT_EQ(t.study_uid, p.truth.study_uid);
    EXPECT_EQ(t.frame_of_reference_uid, p.truth.frame_of_reference_uid);
    ASSERT_EQ(t.fiducials_mm.size(), p.truth.fiducials_mm.size());
    for (std::size_t i = 0; i < t.fiducials_mm.size(); ++i) {
        EXPECT_LT((t.fiducials_mm[i] - p.truth.fiducials_mm[i]).norm(), 1e-12);
    }
    EXPECT_EQ(t.canal_path_mm, p.truth.canal_path_mm);
    EXPECT_DOUBLE_EQ(t.canal_radius_mm, p.truth.canal_radius_mm);
    EXPECT_DOUBLE_EQ(t.bead_diameter_mm, p.truth.bead_diameter_mm);
    EXPECT_EQ(t.site46_crest_mm, p.truth.site46_crest_mm);
    EXPECT_EQ(t.site46_axis, p.truth.site46_axis);
    EXPECT_DOUBLE_EQ(t.site46_bone_height_mm, p.truth.site46_bone_height_mm);
    ASSERT_EQ(t.teeth.size(), p.truth.teeth.size());
    for (std::size_t i = 0; i < t.teeth.size(); ++i) {
        EXPECT_EQ(t.teeth[i].fdi, p.truth.teeth[i].fdi);
        EXPECT_EQ(t.teeth[i].crown_mm, p.truth.teeth[i].crown_mm);
        EXPECT_EQ(t.teeth[i].apex_mm, p.truth.teeth[i].apex_mm);
        EXPECT_DOUBLE_EQ(t.teeth[i].radius_mm, p.truth.teeth[i].radius_mm);
    }
    EXPECT_TRUE(t.tube_to_image.isApprox(p.truth.tube_to_image, 1e-12));
}

TEST(PhantomTruth, BadTruthIsRefusedNamingTheField) {
    const auto p = generateJawPhantom({.seed = 3, .voxel_mm = 2.0, .noise_hu = 0});
    const nlohmann::json good = truthToJson(p.truth);
    auto j = good;
    j.erase("canal_path_mm");
    EXPECT_NE(errorOf([&] { truthFromJson(j, "t.json"); }).find("canal_path_mm"), std::string::npos);
    j = good;
    j["extra"] = 1;
    EXPECT_NE(errorOf([&] { truthFromJson(j, "t.json"); }).find("extra"), std::string::npos);
    j = good;
    j["site46"]["axis"] = {0, 0, -2};
    EXPECT_NE(errorOf([&] { truthFromJson(j, "t.json"); }).find("axis"), std::string::npos);
    j = good;
    j["format"] = "something else";
    EXPECT_NE(errorOf([&] { truthFromJson(j, "t.json"); }).find("format"), std::string::npos);
    j = good;
    j["tube_to_image"]["rotation"] = {1, 0, 0, 0, 1, 0, 0, 0, 2};
    EXPECT_NE(errorOf([&] { truthFromJson(j, "t.json"); }).find("rotation"), std::string::npos);
    j = good;
    j["fiducials_mm"][2] = {1, 2};
    const std::string e = errorOf([&] { truthFromJson(j, "t.json"); });
    EXPECT_NE(e.find("t.json"), std::string::npos) << e;
    EXPECT_NE(e.find("fiducials_mm"), std::string::npos) << e;
}

TEST(FiducialLayout, ShippedLayoutLoads) {
    const auto layout = loadFiducialLayout(TRIDENT_SOURCE_DIR "/resources/fiducials/u_tube.json");
    EXPECT_EQ(layout.name, "u_tube");
    EXPECT_DOUBLE_EQ(layout.bead_diameter_mm, 1.5);
    EXPECT_EQ(layout.beads_mm.size(), 8u);
}

TEST(FiducialLayout, BadLayoutsAreRefusedNamingTheField) {
    const trident::test::TempDir dir;
    const auto err = [&](const std::string& text) {
        const auto f = dir.write("layout.json", text);
        return errorOf([&] { loadFiducialLayout(f); });
    };
    const std::string four = R"([[0,0,0],[10,0,0],[0,10,0],[0,0,10]])";
    EXPECT_EQ(err(R"({"name": "t", "bead_diameter_mm": 1.5, "beads_mm": )" + four + "}"), "<no error>");
    EXPECT_NE(err(R"({"name": "t", "bead_diameter_mm": 1.5, "beads_mm": [[0,0,0],[10,0,0],[0,10,0]]})").find("beads_mm"),
              std::string::npos);
    EXPECT_NE(err(R"({"name": "t", "bead_diameter_mm": 1.5, "beads_mm": [[0,0,0],[10,0,0],[0,10,0],[10,10,0]]})")
                  .find("coplanar"),
              std::string::npos);
    EXPECT_NE(err(R"({"name": "t", "bead_diameter_mm": 1.5, "beads_mm": [[0,0,0],[10,0,0],[0,10,0],[0,0,10],[0.5,0,0]]})")
                  .find("closer than"),
              std::string::npos);
    EXPECT_NE(err(R"({"name": "t", "bead_diameter_mm": -1, "beads_mm": )" + four + "}").find("bead_diameter_mm"),
              std::string::npos);
    EXPECT_NE(err(R"({"name": "t", "diameter": 1.5, "beads_mm": )" + four + "}").find("diameter"), std::string::npos);
    EXPECT_NE(err(R"({"name": "t", "bead_diameter_mm": 1.5, "beads_mm": [[0,0,0],[10,0,0],[0,10,"x"],[0,0,10]]})")
                  .find("beads_mm"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { loadFiducialLayout(dir.path() / "missing.json"); }).find("missing.json"), std::string::npos);
}

}  // namespace
