// Plan and anatomy files: round trips and errors that name the field.
#include <gtest/gtest.h>

#include "../config_error.hpp"
#include "../test_files.hpp"
#include "block_volume.hpp"
#include "trident/planning/plan.hpp"
#include "trident/planning/plan_file.hpp"
#include "trident/sdk/errors.hpp"

namespace pl = trident::planning;

namespace {

using trident::test::errorOf;

trident::ImplantPlan samplePlan() {
    trident::ImplantPlan p;
    p.series_uid = "1.2.826.0.1.3680043.9.7777.1";
    p.implant = {"Generic bone-level", "GBL-4.1x10", 4.1, 10.0};
    p.entry_mm = {1.25, -2.5, 0.125};
    p.apex_mm = {1.25, -2.5, -9.875};
    p.findings.push_back({"nerve_distance", "warning", "1.50 mm to the nerve canal", 1.5});
    p.findings.push_back({"implant_distance", "info", "no other implants planned", std::nan("")});
    return p;
}

}  // namespace

TEST(PlanFile, SaveAndLoadGiveTheSamePlan) {
    trident::test::TempDir dir;
    const auto p = samplePlan();
    pl::savePlan(p, dir.path() / "plan.json");
    const auto q = pl::loadPlan(dir.path() / "plan.json");
    EXPECT_EQ(q.series_uid, p.series_uid);
    EXPECT_EQ(q.implant.id, p.implant.id);
    EXPECT_EQ(q.implant.system, p.implant.system);
    EXPECT_DOUBLE_EQ(q.implant.diameter_mm, 4.1);
    EXPECT_DOUBLE_EQ(q.implant.length_mm, 10.0);
    EXPECT_EQ(q.entry_mm, p.entry_mm);
    EXPECT_EQ(q.apex_mm, p.apex_mm);
    ASSERT_EQ(q.findings.size(), 2u);
    EXPECT_EQ(q.findings[0].name, "nerve_distance");
    EXPECT_EQ(q.findings[0].severity, "warning");
    EXPECT_DOUBLE_EQ(q.findings[0].value, 1.5);
    EXPECT_TRUE(std::isnan(q.findings[1].value));
    // The JSON uses the agreed keys (the deviation report reads entry_mm and apex_mm).
    const auto j = pl::planToJson(p);
    for (const char* k : {"series_uid", "implant", "entry_mm", "apex_mm", "findings"}) EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_TRUE(j["findings"][1]["value"].is_null());
}

TEST(PlanFile, ACheckedPlanSurvivesTheRoundTripAndChecksTheSame) {
    trident::test::TempDir dir;
    const auto v = trident::test::boneBlock();
    pl::ImplantLibraryEntry e;
    e.spec = {"Generic bone-level", "GBL-4.1x10", 4.1, 10.0};
    auto p = pl::checkPlan(v, pl::makePlan(v, e, {0.3, 0.2, 0}, {0.5, 0.2, -5}), {});
    pl::savePlan(p, dir.path() / "p.json");
    const auto q = pl::checkPlan(v, pl::loadPlan(dir.path() / "p.json"), {});
    ASSERT_EQ(q.findings.size(), p.findings.size());
    for (std::size_t i = 0; i < q.findings.size(); ++i) {
        EXPECT_EQ(q.findings[i].name, p.findings[i].name);
        EXPECT_EQ(q.findings[i].severity, p.findings[i].severity);
        if (std::isfinite(p.findings[i].value)) {
            EXPECT_NEAR(q.findings[i].value, p.findings[i].value, 1e-9);
        }
    }
}

TEST(PlanFile, BadPlansNameTheField) {
    auto j = pl::planToJson(samplePlan());
    j.erase("series_uid");
    EXPECT_NE(errorOf([&] { pl::planFromJson(j, "p.json"); }).find("p.json: /series_uid: required field is missing"),
              std::string::npos);
    j = pl::planToJson(samplePlan());
    j["implant"]["diameter_mm"] = "wide";
    EXPECT_NE(errorOf([&] { pl::planFromJson(j, "p.json"); }).find("p.json: /implant/diameter_mm: expected a number"),
              std::string::npos);
    j = pl::planToJson(samplePlan());
    j["apex_mm"] = {1, 2};
    EXPECT_NE(errorOf([&] { pl::planFromJson(j, "p.json"); }).find("p.json: /apex_mm: expected an array of 3"),
              std::string::npos);
    j = pl::planToJson(samplePlan());
    j["apex_mm"] = j["entry_mm"];
    EXPECT_NE(errorOf([&] { pl::planFromJson(j, "p.json"); }).find("p.json: /apex_mm: expected the apex at least 1 mm"),
              std::string::npos);
    j = pl::planToJson(samplePlan());
    j["findings"][0]["severity"] = "fatal";
    EXPECT_NE(errorOf([&] { pl::planFromJson(j, "p.json"); }).find("p.json: /findings/0/severity: expected one of info"),
              std::string::npos);
    j = pl::planToJson(samplePlan());
    j["entry"] = {0, 0, 0};
    EXPECT_NE(errorOf([&] { pl::planFromJson(j, "p.json"); }).find("p.json: /entry: unknown key"), std::string::npos);
    trident::test::TempDir dir;
    const auto f = dir.write("broken.json", "{\"series_uid\": \n");
    EXPECT_NE(errorOf([&] { pl::loadPlan(f); }).find("broken.json:2"), std::string::npos);
}

TEST(AnatomyFile, RoundTripAndErrors) {
    pl::Anatomy a;
    a.nerve_canal_mm = {{0, -10, -14}, {0, 0, -14.5}, {0, 10, -14}};
    a.nerve_canal_radius_mm = 1.4;
    a.teeth.push_back({45, {0, 8, 2}, {0, 8, -12}, 3.0});
    a.other_implants.push_back(samplePlan());
    const auto b = pl::anatomyFromJson(pl::anatomyToJson(a), "a.json");
    ASSERT_EQ(b.nerve_canal_mm.size(), 3u);
    EXPECT_EQ(b.nerve_canal_mm[1], a.nerve_canal_mm[1]);
    EXPECT_DOUBLE_EQ(b.nerve_canal_radius_mm, 1.4);
    ASSERT_EQ(b.teeth.size(), 1u);
    EXPECT_EQ(b.teeth[0].fdi, 45);
    EXPECT_EQ(b.teeth[0].apex_mm, a.teeth[0].apex_mm);
    ASSERT_EQ(b.other_implants.size(), 1u);
    EXPECT_EQ(b.other_implants[0].implant.id, "GBL-4.1x10");

    auto j = pl::anatomyToJson(a);
    j["teeth"][0]["fdi"] = 99;
    EXPECT_NE(errorOf([&] { pl::anatomyFromJson(j, "a.json"); }).find("a.json: /teeth/0/fdi: expected an integer in [11, 88]"),
              std::string::npos);
    j = pl::anatomyToJson(a);
    j["nerve_canal_mm"][2] = {0, "x", 0};
    EXPECT_NE(errorOf([&] { pl::anatomyFromJson(j, "a.json"); }).find("a.json: /nerve_canal_mm/2/1: expected a finite number"),
              std::string::npos);
    j = pl::anatomyToJson(a);
    j["other_implants"][0].erase("implant");
    EXPECT_NE(errorOf([&] { pl::anatomyFromJson(j, "a.json"); }).find("a.json: /other_implants/0/implant: required"),
              std::string::npos);
    j = pl::anatomyToJson(a);
    j["nerve_canal_radius_mm"] = 0;
    EXPECT_NE(errorOf([&] { pl::anatomyFromJson(j, "a.json"); }).find("a.json: /nerve_canal_radius_mm"),
              std::string::npos);
    EXPECT_TRUE(pl::anatomyFromJson(nlohmann::json::object(), "empty.json").nerve_canal_mm.empty());
}
