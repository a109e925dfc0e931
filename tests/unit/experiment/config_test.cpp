// The experiment's JSON configuration: the registration and measurement switches, their parameters, the
// refusals naming the field, and the echo in report.json's parameters.
#include <gtest/gtest.h>

#include "../config_error.hpp"
#include "trident/experiment/experiment.hpp"

namespace {

using trident::experiment::ExperimentConfig;

ExperimentConfig read(const std::string& text) {
    const auto json = trident::config::parseJson(text, "experiment.json");
    return trident::experiment::readConfig(trident::config::JsonReader(json, "experiment.json"));
}

std::string errorOf(const std::string& text) {
    return trident::test::errorOf([&] { (void)read(text); });
}

}  // namespace

TEST(ExperimentConfig, DefaultsAreFiducialRegistrationAndTheTruePath) {
    const auto c = read("{}");
    EXPECT_EQ(c.registration, "fiducial");
    EXPECT_EQ(c.measure, "true_path");
    EXPECT_DOUBLE_EQ(c.trace_noise_mm, 0.1);
    EXPECT_EQ(c.trace_points_per_tooth, 150);
    EXPECT_DOUBLE_EQ(c.landmark_touch_error_mm, 0.5);
    EXPECT_DOUBLE_EQ(c.postop_voxel_mm, 0.4);
}

TEST(ExperimentConfig, ReadsAndEchoesTheNewKeys) {
    const auto c = read(R"({"registration": "trace", "trace_noise_mm": 0.2, "trace_points_per_tooth": 100,
        "trace_outlier_fraction": 0.05, "landmark_touch_error_mm": 0.3, "measure": "postop_ct",
        "postop_voxel_mm": 0.3, "postop_noise_hu": 40, "postop_streak_hu": 0, "postop_rotation_deg": 5,
        "postop_shift_mm": 2})");
    EXPECT_EQ(c.registration, "trace");
    EXPECT_EQ(c.measure, "postop_ct");
    const auto j = trident::experiment::toJson(c);
    EXPECT_EQ(j.at("registration"), "trace");
    EXPECT_EQ(j.at("trace_noise_mm"), 0.2);
    EXPECT_EQ(j.at("trace_points_per_tooth"), 100);
    EXPECT_EQ(j.at("trace_outlier_fraction"), 0.05);
    EXPECT_EQ(j.at("landmark_touch_error_mm"), 0.3);
    EXPECT_EQ(j.at("measure"), "postop_ct");
    EXPECT_EQ(j.at("postop_voxel_mm"), 0.3);
    EXPECT_EQ(j.at("postop_noise_hu"), 40);
    EXPECT_EQ(j.at("postop_streak_hu"), 0);
    EXPECT_EQ(j.at("postop_rotation_deg"), 5);
    EXPECT_EQ(j.at("postop_shift_mm"), 2);
}

TEST(ExperimentConfig, RefusalsNameTheField) {
    const auto bad_registration = errorOf(R"({"registration": "icp"})");
    EXPECT_NE(bad_registration.find("registration"), std::string::npos) << bad_registration;
    EXPECT_NE(bad_registration.find("fiducial or trace"), std::string::npos) << bad_registration;
    const auto bad_measure = errorOf(R"({"measure": "calipers"})");
    EXPECT_NE(bad_measure.find("measure"), std::string::npos) << bad_measure;
    EXPECT_NE(bad_measure.find("true_path or postop_ct"), std::string::npos) << bad_measure;
    EXPECT_NE(errorOf(R"({"registration": 3})").find("registration"), std::string::npos);
    EXPECT_NE(errorOf(R"({"trace_noise_mm": -1})").find("trace_noise_mm"), std::string::npos);
    EXPECT_NE(errorOf(R"({"trace_points_per_tooth": 10})").find("trace_points_per_tooth"), std::string::npos);
    EXPECT_NE(errorOf(R"({"postop_voxel_mm": 0})").find("postop_voxel_mm"), std::string::npos);
}
