// Plans, actual axes and trial series from JSON; bad input names the file and the field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "../config_error.hpp"
#include "trident/deviation/input.hpp"
#include "trident/sdk/errors.hpp"

namespace dv = trident::deviation;
namespace fs = std::filesystem;
using Eigen::Vector3d;

namespace {

fs::path dir() {
    static const fs::path d = [] {
        auto p = fs::temp_directory_path() / ("trident_deviation_input_" + std::to_string(::getpid()));
        fs::remove_all(p);
        fs::create_directories(p);
        return p;
    }();
    return d;
}

fs::path write(const std::string& name, const std::string& text) {
    const auto p = dir() / name;
    std::ofstream(p) << text;
    return p;
}

// The error of `f`, which must throw ConfigError.
using trident::test::errorOf;

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(Input, PlanFromPlannerJsonReadsOnlyEntryAndApex) {
    const auto p = write("plan.json", R"({"series_uid": "1.2.3", "implant": {"id": "BL-4.1x10"},
        "entry_mm": [1, 2, 3], "apex_mm": [1, 2, -7], "findings": []})");
    const auto plan = dv::loadPlanAxis(p);
    EXPECT_EQ(plan.entry, Vector3d(1, 2, 3));
    EXPECT_EQ(plan.apex, Vector3d(1, 2, -7));
    const auto short_form = dv::loadPlanAxis(write("plan2.json", R"({"entry": [0, 0, 0], "apex": [0, 0, 5]})"));
    EXPECT_EQ(short_form.apex, Vector3d(0, 0, 5));
    EXPECT_EQ(plan.implant_diameter_mm, 0.0);  // not given
    const auto with_d = dv::loadPlanAxis(write("plan3.json", R"({"implant": {"id": "x", "diameter_mm": 4.1},
        "entry_mm": [0, 0, 0], "apex_mm": [0, 0, -10]})"));
    EXPECT_DOUBLE_EQ(with_d.implant_diameter_mm, 4.1);
    const auto r = dv::makeTrialRecord("t", with_d, dv::actualAxisFromJson(
        trident::config::JsonReader(nlohmann::json::parse(R"({"entry": [0, 0, 0], "apex": [0, 0, -10]})"), "a"), with_d));
    EXPECT_DOUBLE_EQ(r.implant_diameter_mm, 4.1);
}

TEST(Input, BadPlansNameTheFileAndField) {
    const auto missing = write("nope.json", R"({"entry_mm": [1, 2, 3]})");
    auto e = errorOf([&] { dv::loadPlanAxis(missing); });
    EXPECT_TRUE(contains(e, "nope.json")) << e;
    EXPECT_TRUE(contains(e, "/apex_mm")) << e;
    e = errorOf([&] { dv::loadPlanAxis(write("bad.json", R"({"entry_mm": [1, 2], "apex_mm": [1, 2, 3]})")); });
    EXPECT_TRUE(contains(e, "bad.json: /entry_mm")) << e;
    e = errorOf([&] { dv::loadPlanAxis(write("same.json", R"({"entry": [1, 2, 3], "apex": [1, 2, 3]})")); });
    EXPECT_TRUE(contains(e, "same.json: /apex")) << e;
    e = errorOf([&] { dv::loadPlanAxis(write("both.json", R"({"entry": [1, 2, 3], "entry_mm": [1, 2, 3], "apex": [0, 0, 0]})")); });
    EXPECT_TRUE(contains(e, "both.json")) << e;
    e = errorOf([&] { dv::loadPlanAxis(dir() / "absent.json"); });
    EXPECT_TRUE(contains(e, "absent.json")) << e;
    e = errorOf([&] { dv::loadPlanAxis(write("syntax.json", "{\"entry\": [1, 2,\n")); });
    EXPECT_TRUE(contains(e, "syntax.json:")) << e;
}

TEST(Input, ActualFromEndpointsOrBoreholePoints) {
    const dv::PlanAxis plan{Vector3d(0, 0, 0), Vector3d(0, 0, -10)};
    const auto given = dv::loadActualAxis(write("a1.json", R"({"entry": [0.1, 0, 0], "apex": [0.1, 0, -10]})"), plan);
    EXPECT_EQ(given.entry, Vector3d(0.1, 0, 0));
    EXPECT_TRUE(given.points.empty());
    EXPECT_FALSE(given.fit.has_value());
    const auto fitted = dv::loadActualAxis(
        write("a2.json", R"({"label": "hole 3", "borehole_points": [[0.2, 0, -9], [0.2, 0, -3], [0.2, 0, -0.5], [0.2, 0, -6]]})"),
        plan);
    EXPECT_EQ(fitted.label, "hole 3");
    ASSERT_TRUE(fitted.fit.has_value());
    EXPECT_EQ(fitted.fit->points, 4);
    EXPECT_NEAR((fitted.entry - Vector3d(0.2, 0, -0.5)).norm(), 0.0, 1e-9);  // oriented like the plan
    EXPECT_NEAR((fitted.apex - Vector3d(0.2, 0, -9)).norm(), 0.0, 1e-9);
    const auto record = dv::makeTrialRecord("t", plan, fitted);
    EXPECT_NEAR(record.deviation.entry_mm, std::hypot(0.2, 0.5), 1e-9);
    EXPECT_NEAR(record.deviation.depth_mm, -1.0, 1e-9);
    EXPECT_EQ(record.points.size(), 4u);
}

TEST(Input, BadActualsNameTheFileAndField) {
    const dv::PlanAxis plan{Vector3d(0, 0, 0), Vector3d(0, 0, -10)};
    auto e = errorOf([&] { dv::loadActualAxis(write("b1.json", R"({"borehole_points": [[0, 0, 0], [0, 0, "x"]]})"), plan); });
    EXPECT_TRUE(contains(e, "b1.json: /borehole_points/1/2")) << e;
    e = errorOf([&] { dv::loadActualAxis(write("b2.json", R"({"borehole_points": [[0, 0, 0]]})"), plan); });
    EXPECT_TRUE(contains(e, "b2.json: /borehole_points")) << e;
    EXPECT_TRUE(contains(e, "at least 2")) << e;
    e = errorOf([&] { dv::loadActualAxis(write("b3.json", R"({"entry": [0, 0, 0], "apx": [0, 0, 1]})"), plan); });
    EXPECT_TRUE(contains(e, "b3.json: /apx")) << e;
    e = errorOf([&] { dv::loadActualAxis(write("b4.json", R"({"entry": [0, 0, 0]})"), plan); });
    EXPECT_TRUE(contains(e, "b4.json: /apex")) << e;
    e = errorOf([&] { dv::loadActualAxis(write("b5.json", R"({})"), plan); });
    EXPECT_TRUE(contains(e, "b5.json")) << e;
    e = errorOf([&] {
        dv::loadActualAxis(write("b6.json", R"({"entry": [0, 0, 0], "apex": [0, 0, 1], "tip_path": [[0, 0, 0], [0, 0, 1]]})"),
                           plan);
    });
    EXPECT_TRUE(contains(e, "only one")) << e;
}

TEST(Input, TrialSeriesWithInlineAndFilePlans) {
    write("series_plan.json", R"({"entry_mm": [0, 0, 0], "apex_mm": [0, 0, -10], "series_uid": "1.2"})");
    write("series_actual.json", R"({"entry": [0, 0.3, 0], "apex": [0, 0.3, -10]})");
    const auto f = write("series.json", R"({"parameters": {"seed": 3},
        "trials": [{"label": "A", "plan": "series_plan.json", "actual": "series_actual.json"},
                   {"plan": {"entry": [0, 0, 0], "apex": [0, 0, -10]},
                    "actual": {"tip_path": [[0, 0, 0.5], [0, 0, -2], [0, 0, -10.5]]}}]})");
    const auto s = dv::loadTrialSeries(f);
    ASSERT_EQ(s.trials.size(), 2u);
    EXPECT_EQ(s.trials[0].label, "A");
    EXPECT_EQ(s.trials[1].label, "trial 2");
    EXPECT_NEAR(s.trials[0].deviation.entry_mm, 0.3, 1e-12);
    EXPECT_NEAR(s.trials[1].deviation.depth_mm, 0.5, 1e-9);
    EXPECT_NEAR(s.trials[1].deviation.entry_mm, 0.5, 1e-9);
    EXPECT_EQ(s.parameters.at("seed"), 3);
}

TEST(Input, BadSeriesNameTheFileAndField) {
    auto e = errorOf([&] {
        dv::loadTrialSeries(write("s1.json", R"({"trials": [{"plan": {"entry": [0, 0, 0], "apex": [0, 0, -10]},
            "actual": {"entry": [0, 0, 0], "apex": [0, 0, -10]}}, {"plan": {"entry": [0, 0, 0], "apex": [0, 0, -10]},
            "actual": {"entry": [0, 0, 0], "apex": [0, 0]}}]})"));
    });
    EXPECT_TRUE(contains(e, "s1.json: /trials/1/actual/apex")) << e;
    e = errorOf([&] { dv::loadTrialSeries(write("s2.json", R"({"trials": []})")); });
    EXPECT_TRUE(contains(e, "s2.json: /trials")) << e;
    e = errorOf([&] { dv::loadTrialSeries(write("s3.json", R"({"trials": [{"plan": "missing_plan.json", "actual": {}}]})")); });
    EXPECT_TRUE(contains(e, "missing_plan.json")) << e;
    e = errorOf([&] { dv::loadTrialSeries(write("s4.json", R"({"trials": [{"actual": {}}]})")); });
    EXPECT_TRUE(contains(e, "s4.json: /trials/0/plan")) << e;
    e = errorOf([&] { dv::loadTrialSeries(write("s5.json", R"({"trial": []})")); });
    EXPECT_TRUE(contains(e, "s5.json: /trial")) << e;
}
