// The fiducial_registration plugin through the registry: kind, configuration, frames.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "trident/kernel/plugin_registry.hpp"

using namespace trident;

namespace {

const std::filesystem::path kPlugin = std::filesystem::path(TRIDENT_PLUGIN_DIR) / "fiducial_registration.so";

RegistrationInput input(const std::string& moving_frame = "reference") {
    const std::vector<Eigen::Vector3d> image = {{-25, 0, 0}, {-20, 18, 4}, {-6, 30, 0}, {9, 29, 5}, {21, 17, -2}};
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.rotate(Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitZ()));
    t.pretranslate(Eigen::Vector3d(5, 6, 7));
    RegistrationInput in;
    for (const auto& p : image) {
        in.fixed.push_back({"image", p});
        in.moving.push_back({moving_frame, t.inverse() * p});
    }
    in.targets.push_back({"image", Eigen::Vector3d(0, 15, -15)});
    return in;
}

PluginConfig params(const std::string& json) {
    PluginConfig c;
    c.params_json = json;
    c.source = "site.json";
    c.pointer = "/registration/params";
    return c;
}

}  // namespace

TEST(RegistrationPlugin, RegistersThroughTheSdkInterface) {
    kernel::PluginRegistry r;
    ASSERT_TRUE(r.load(kPlugin)) << (r.refused().empty() ? "" : r.refused()[0].reason);
    ASSERT_EQ(r.loaded().size(), 1u);
    EXPECT_EQ(r.loaded()[0].kinds, std::vector<PluginKind>{PluginKind::Registration});
    auto method = r.createRegistration("fiducial_registration");
    method->configure(params(R"({"fle_mm": 0.3, "outlier_factor": 3})"));
    const auto res = method->registerPoints(input());
    EXPECT_EQ(res.moving_to_fixed.from(), "reference");
    EXPECT_EQ(res.moving_to_fixed.to(), "image");
    EXPECT_LT(res.fre_rms_mm, 1e-9);
    ASSERT_EQ(res.fre_mm.size(), 5u);
    ASSERT_EQ(res.predicted_tre_mm.size(), 1u);
    EXPECT_GT(res.predicted_tre_mm[0], 0.3 / std::sqrt(5.0));
    EXPECT_LT((res.moving_to_fixed.applyToPoint(input().moving[2].p) - input().fixed[2].p).norm(), 1e-9);
}

TEST(RegistrationPlugin, NamesBadParametersAndMixedFrames) {
    kernel::PluginRegistry r;
    ASSERT_TRUE(r.load(kPlugin));
    auto method = r.createRegistration("fiducial_registration");
    try {
        method->configure(params(R"({"fle": 0.3})"));
        ADD_FAILURE() << "an unknown key was accepted";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("site.json"), std::string::npos) << e.what();
    }
    method->configure(params("{}"));
    auto in = input();
    in.moving[3].frame = "tracker";
    EXPECT_THROW(method->registerPoints(in), FrameMismatchError);
    in = input();
    in.targets[0].frame = "reference";
    EXPECT_THROW(method->registerPoints(in), FrameMismatchError);
    in = input();
    in.fixed.resize(2);
    in.moving.resize(2);
    const auto two = method->registerPoints(in);
    EXPECT_FALSE(two.accepted);
    EXPECT_EQ(two.refusal, "too_few_points");
    EXPECT_FALSE(two.message.empty());
}

TEST(RegistrationPlugin, AFitBeyondTheConfiguredLimitIsRefusedNotReturned) {
    kernel::PluginRegistry r;
    ASSERT_TRUE(r.load(kPlugin));
    auto method = r.createRegistration("fiducial_registration");
    method->configure(params(R"({"fle_mm": 0.5, "max_fre_mm": 0.2, "max_fiducial_error_mm": 0.4})"));
    auto in = input();
    in.moving[1].p += Eigen::Vector3d(0.6, 0.5, 0.0);  // FRE about 0.6 mm at that fiducial
    const auto refused = method->registerPoints(in);
    EXPECT_FALSE(refused.accepted) << "a fit beyond the limits was accepted";
    EXPECT_EQ(refused.refusal, "poor_fit");
    EXPECT_NE(refused.message.find("registration.max_fre_mm 0.2"), std::string::npos) << refused.message;
    EXPECT_NE(refused.message.find("fiducial 2"), std::string::npos) << refused.message;
    EXPECT_EQ(refused.retouch, std::vector<int>{1});
    EXPECT_EQ(nlohmann::json::parse(refused.report_json).at("accepted"), false);
    // The site's limits (RegistrationInput::limits) apply when the parameters give none; the plugin's own
    // limits only tighten them.
    method->configure(params(R"({"fle_mm": 0.5})"));
    const auto accepted = method->registerPoints(in);
    EXPECT_TRUE(accepted.accepted) << accepted.message;
    EXPECT_LT(accepted.fre_rms_mm, 1.0);
    in.limits.max_fre_mm = 0.2;
    in.limits.max_fiducial_error_mm = 0.4;
    EXPECT_FALSE(method->registerPoints(in).accepted);
}
