#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <string>

#include "../test_files.hpp"
#include "trident/instrument_calibration/axis.hpp"
#include "trident/instrument_calibration/drill.hpp"
#include "trident/instrument_calibration/instrument_file.hpp"
#include "trident/sdk/errors.hpp"

namespace ic = trident::instrument_calibration;
using trident::test::TempDir;

namespace {

trident::InstrumentModel sample() {
    trident::InstrumentModel m;
    m.name = "handpiece-A";
    m.tool = "handpiece";
    m.tip_mm = Eigen::Vector3d(-7.123456789012345, 4.5, -171.25);
    m.axis = Eigen::Vector3d(0.1, -0.2, 0.9).normalized();
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
    t.translation() = Eigen::Vector3d(-8, 5, -140);
    m.drill_model_to_tool = trident::RigidTransform(trident::frames::kDrillModel, m.tool, t);
    m.drill_lengths_mm = {20.0, 35.0};
    return m;
}

const char* kValid = R"({"name": "hp", "tool": "handpiece", "tip_mm": [1, 2, 3], "axis": [0, 0, 2],
  "drill_model_to_tool": [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1],
  "drill_lengths_mm": [20, 35]})";

std::string loadError(const std::filesystem::path& p) {
    try {
        ic::loadInstrumentFile(p);
    } catch (const trident::ConfigError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected a ConfigError for " << p;
    return {};
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
}

}  // namespace

TEST(InstrumentFile, RoundTripIsExact) {
    TempDir dir;
    const auto m = sample();
    const auto path = dir.path() / "hp.json";
    ic::saveInstrumentFile(m, path);
    const auto r = ic::loadInstrumentFile(path);
    EXPECT_EQ(r.name, m.name);
    EXPECT_EQ(r.tool, m.tool);
    EXPECT_EQ(r.tip_mm, m.tip_mm);
    EXPECT_LT((r.axis - m.axis).norm(), 1e-15);
    EXPECT_EQ(r.drill_model_to_tool.matrix().matrix(), m.drill_model_to_tool.matrix().matrix());
    EXPECT_EQ(r.drill_model_to_tool.from(), trident::frames::kDrillModel);
    EXPECT_EQ(r.drill_model_to_tool.to(), "handpiece");
    EXPECT_EQ(r.drill_lengths_mm, m.drill_lengths_mm);
}

TEST(InstrumentFile, ReadsAValidFileAndNormalisesTheAxis) {
    TempDir dir;
    const auto m = ic::loadInstrumentFile(dir.write("hp.json", kValid));
    EXPECT_EQ(m.axis, Eigen::Vector3d::UnitZ());
    EXPECT_EQ(m.tip_mm, Eigen::Vector3d(1, 2, 3));
    EXPECT_TRUE(m.drill_model_to_tool.matrix().isApprox(Eigen::Isometry3d::Identity()));
    const auto empty = ic::loadInstrumentFile(dir.write("e.json", replaced(kValid, "[20, 35]", "[]")));
    EXPECT_TRUE(empty.drill_lengths_mm.empty());
}

TEST(InstrumentFile, ValidationErrorsNameFileAndPath) {
    TempDir dir;
    struct Case {
        std::string text;
        const char* where;
        const char* what;
    };
    const std::string v = kValid;
    const Case cases[] = {
        {replaced(v, R"("tip_mm": [1, 2, 3], )", ""), "bad.json: /tip_mm", "required field is missing"},
        {replaced(v, R"("name": "hp")", R"("name": "hp", "colour": "red")"), "bad.json: /colour", "unknown key"},
        {replaced(v, R"("name": "hp")", R"("name": "")"), "bad.json: /name", "non-empty string"},
        {replaced(v, "[0, 0, 2]", "[0, 0, 0]"), "bad.json: /axis", "non-zero direction"},
        {replaced(v, "[1, 2, 3]", "[1, 2]"), "bad.json: /tip_mm", "an array of 3 finite numbers"},
        {replaced(v, "0, 0, 0, 1]", "0, 0, 1]"), "bad.json: /drill_model_to_tool", "an array of 16 finite numbers"},
        {replaced(v, "[1, 0, 0, 0,", "[1, 0, 0, \"x\","), "bad.json: /drill_model_to_tool/3", "finite number"},
        {replaced(v, "[1, 0, 0, 0,", "[1, 0.5, 0, 0,"), "bad.json: /drill_model_to_tool", "not orthonormal"},
        {replaced(v, "[1, 0, 0, 0,", "[-1, 0, 0, 0,"), "bad.json: /drill_model_to_tool", "reflection"},
        {replaced(v, "0, 0, 0, 1]", "0, 0, 2, 1]"), "bad.json: /drill_model_to_tool", "last row"},
        {replaced(v, "[20, 35]", "[20, -35]"), "bad.json: /drill_lengths_mm/1", "a finite number > 0"},
        {replaced(v, "[20, 35]", "20"), "bad.json: /drill_lengths_mm", "expected an array"},
        {"{\"name\": \"hp\",\n  \"tool\": }", "bad.json:2:", "invalid JSON"},
        {"[1, 2]", "bad.json: /", "expected an object"},
    };
    for (const auto& c : cases) {
        const std::string msg = loadError(dir.write("bad.json", c.text));
        EXPECT_NE(msg.find(c.where), std::string::npos) << msg;
        EXPECT_NE(msg.find(c.what), std::string::npos) << msg;
    }
    EXPECT_NE(loadError(dir.path() / "absent.json").find("file not found"), std::string::npos);
}

TEST(InstrumentFile, SaveRefusesAnInvalidModelAndAnUnwritablePath) {
    TempDir dir;
    auto m = sample();
    m.name.clear();
    EXPECT_THROW(ic::saveInstrumentFile(m, dir.path() / "x.json"), trident::ConfigError);
    EXPECT_THROW(ic::saveInstrumentFile(sample(), dir.path() / "no" / "such" / "x.json"), trident::ConfigError);
}

TEST(InstrumentFile, MakeFromCalibrations) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 0).normalized()).toRotationMatrix();
    t.translation() = Eigen::Vector3d(3, -4, -120);
    const Eigen::Vector3d m1(0, 0, 20), m2(0, 0, 35);
    const auto axis = ic::calibrateAxis(t * m1, 20.0, t * m2, 35.0);
    const auto drill = ic::calibrateDrillTwoBalls(m1, m2, axis);
    const auto model = ic::makeInstrumentModel("hp", "handpiece", axis, &drill);
    EXPECT_EQ(model.tip_mm, axis.long_tip_mm);
    EXPECT_EQ(model.axis, axis.axis);
    EXPECT_EQ(model.drill_lengths_mm, (std::vector<double>{20.0, 35.0}));
    EXPECT_EQ(model.drill_model_to_tool.to(), "handpiece");
    EXPECT_TRUE(model.drill_model_to_tool.matrix().isApprox(drill.drill_model_to_tool));
    const auto mounted = ic::makeInstrumentModel("hp", "handpiece", axis, nullptr, 28.0);
    EXPECT_LT((mounted.tip_mm - t * Eigen::Vector3d(0, 0, 28)).norm(), 1e-9);  // eq. 18
    EXPECT_TRUE(mounted.drill_model_to_tool.matrix().isApprox(Eigen::Isometry3d::Identity()));
    TempDir dir;
    ic::saveInstrumentFile(model, dir.path() / "hp.json");
    EXPECT_EQ(ic::loadInstrumentFile(dir.path() / "hp.json").tip_mm, model.tip_mm);
}
