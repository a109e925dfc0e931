// The patient side's plugins chosen per site (kernel/roles.hpp): defaults, refusals naming the site
// field, guarded calls, and the kernel's own check of every registration a method accepts.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../unit/test_files.hpp"
#include "trident/kernel/session.hpp"

using namespace trident;
using nlohmann::json;

namespace {

kernel::SiteConfig writeSite(const test::TempDir& dir, const json& changes = json::object()) {
    json site = {{"site", "roles test"}, {"plugins", {{"dirs", {TRIDENT_PLUGIN_DIR, TRIDENT_FIXTURE_PLUGIN_DIR}}}}};
    site.merge_patch(changes);
    const auto file = dir.path() / "site.json";
    std::ofstream(file) << site.dump(2);
    return kernel::loadSiteConfig(file);
}

std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "";
}

// Five fiducials and their touches under a known motion.
RegistrationInput touches(const Eigen::Isometry3d& reference_to_image) {
    RegistrationInput in;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(-25, 0, 0), Eigen::Vector3d(-20, 18, 4), Eigen::Vector3d(-6, 30, 0),
                                    Eigen::Vector3d(9, 29, 5), Eigen::Vector3d(21, 17, -2)}) {
        in.fixed.push_back({frames::kImage, p});
        in.moving.push_back({frames::kReference, reference_to_image.inverse() * p});
    }
    return in;
}

}  // namespace

TEST(PatientRoles, EveryRoleDefaultsToItsInTreePlugin) {
    test::TempDir dir;
    kernel::Session session(writeSite(dir));
    const auto bindings = session.roles().bindings();
    std::map<std::string, std::string> served;
    for (const auto& b : bindings) {
        EXPECT_TRUE(b.problem.empty()) << toString(b.role) << ": " << b.plugin << ": " << b.problem;
        EXPECT_FALSE(b.from_site);
        if (b.is_default) served[std::string(toString(b.role))] = b.plugin;
    }
    EXPECT_EQ(served["volume_source"], "dicom_cbct_loader");
    EXPECT_EQ(served["registration"], "fiducial_registration");
    EXPECT_EQ(served["planner"], "implant_planner");
    EXPECT_EQ(served["reporter"], "deviation_report");
    EXPECT_EQ(served["instrument_model"], "instrument_file");
    EXPECT_NE(session.roles().volumeSource(), nullptr);
    EXPECT_NE(session.roles().planner(), nullptr);
    EXPECT_NE(session.roles().reporter(), nullptr);
    EXPECT_NE(session.roles().instrumentModel(), nullptr);
    EXPECT_EQ(session.roles().defaultRegistrationMethod(), "fiducial_registration");
}

TEST(PatientRoles, AnUnknownPluginOrOneOfAnotherKindIsRefusedNamingTheSiteField) {
    test::TempDir dir;
    {
        kernel::Session session(writeSite(dir, {{"planner", {{"plugin", "no_such_planner"}}}}));
        const auto e = errorOf([&] { session.roles().planner(); });
        EXPECT_NE(e.find("site.json: /planner/plugin"), std::string::npos) << e;
        EXPECT_NE(e.find("plugin 'no_such_planner' is not loaded"), std::string::npos) << e;
        EXPECT_NE(e.find("implant_planner"), std::string::npos) << "the loaded plugins are listed: " << e;
    }
    {
        kernel::Session session(writeSite(dir, {{"volume_source", {{"plugin", "simulated_tracker"}}}}));
        const auto e = errorOf([&] { session.roles().volumeSource(); });
        EXPECT_NE(e.find("site.json: /volume_source/plugin"), std::string::npos) << e;
        EXPECT_NE(e.find("is not a volume_source (it provides: tracker, frame_source)"), std::string::npos) << e;
    }
    {
        kernel::Session session(writeSite(dir, {{"reporter", {{"plugin", "deviation_report"}, {"params", {{"plot", "svg"}}}}}}));
        const auto e = errorOf([&] { session.roles().reporter(); });
        EXPECT_NE(e.find("site.json: /reporter/params/plot"), std::string::npos) << e;
    }
    {
        kernel::Session session(writeSite(dir, {{"registration", {{"methods", {{{"plugin", "fiducial_registration"}}}}}}}));
        const auto e = errorOf([&] { session.roles().registration("lax_registration"); });
        EXPECT_NE(e.find("/registration/methods"), std::string::npos) << e;
        EXPECT_NE(e.find("not offered by this site (offered: fiducial_registration)"), std::string::npos) << e;
    }
    // In the site file itself: a method offered twice, an empty list.
    EXPECT_NE(errorOf([&] {
                  writeSite(dir, {{"registration",
                                   {{"methods", {{{"plugin", "fiducial_registration"}}, {{"plugin", "fiducial_registration"}}}}}}});
              }).find("/registration/methods/1/plugin: plugin 'fiducial_registration' is offered twice"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { writeSite(dir, {{"registration", {{"methods", json::array()}}}}); })
                  .find("/registration/methods: expected at least one registration method"),
              std::string::npos);
}

TEST(PatientRoles, SwappingTheRegistrationPluginInTheSiteChangesTheRegistrationUsed) {
    test::TempDir dir;
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
    truth.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
    truth.pretranslate(Eigen::Vector3d(4, -5, 60));
    auto in = touches(truth);
    {
        kernel::Session session(writeSite(dir));
        const auto r = session.roles().registration()->registerPoints(in);
        ASSERT_TRUE(r.accepted) << r.message;
        EXPECT_EQ(r.method, "fiducial");
        EXPECT_LT((r.moving_to_fixed.matrix().matrix() - truth.matrix()).norm(), 1e-9);
    }
    {
        kernel::Session session(
            writeSite(dir, {{"registration", {{"methods", {{{"plugin", "lax_registration"}, {"params", {{"mode", "exact"}}}}}}}}}));
        EXPECT_EQ(session.roles().registrationMethods(), std::vector<std::string>{"lax_registration"});
        const auto r = session.roles().registration()->registerPoints(in);
        ASSERT_TRUE(r.accepted) << r.message;
        EXPECT_EQ(r.method, "lax");  // the identity: the site's method, not the in-tree one
    }
}

TEST(PatientRoles, AMethodThatAcceptsTooMuchIsHeldToTheSitesLimitsAndFrames) {
    test::TempDir dir;
    const auto in = touches(Eigen::Isometry3d::Identity());
    const auto with = [&](const std::string& mode) {
        kernel::Session session(writeSite(
            dir, {{"registration", {{"methods", {{{"plugin", "lax_registration"}, {"params", {{"mode", mode}}}}}},
                                    {"max_fre_mm", 1.0}, {"max_fiducial_error_mm", 1.5}}}}));
        auto input = in;
        input.limits = session.roles().registrationLimits();
        return session.roles().registration()->registerPoints(input);
    };
    const auto exact = with("exact");
    EXPECT_TRUE(exact.accepted) << exact.message;
    const auto poor = with("poor");
    EXPECT_FALSE(poor.accepted);
    EXPECT_EQ(poor.refusal, "poor_fit");
    EXPECT_NE(poor.message.find("registration method 'lax_registration'"), std::string::npos) << poor.message;
    EXPECT_NE(poor.message.find("registration.max_fre_mm 1"), std::string::npos) << poor.message;
    const auto swapped = with("swapped_frames");
    EXPECT_FALSE(swapped.accepted);
    EXPECT_EQ(swapped.refusal, "frame_mismatch");
    const auto scaled = with("scaled");
    EXPECT_FALSE(scaled.accepted);
    EXPECT_EQ(scaled.refusal, "not_rigid");
    // An exception that is not a trident::Error is a PluginError naming the plugin and the call.
    const auto e = errorOf([&] { with("throw"); });
    EXPECT_EQ(e, "registration plugin 'lax_registration': registerPoints() failed: lax_registration: out of memory (simulated)");
}

TEST(PatientRoles, TheSitesOneFiducialLimitAppliesWhateverTheMethodSays) {
    RegistrationInput in = touches(Eigen::Isometry3d::Identity());
    in.limits.max_fiducial_error_mm = 0.5;
    RegistrationResult r;
    r.method = "any";
    r.moving_to_fixed = RigidTransform(frames::kReference, frames::kImage);
    r.fre_mm = {0.1, 0.2, 0.7, 0.1, std::numeric_limits<double>::quiet_NaN()};
    r.fre_rms_mm = 0.4;
    const auto checked = kernel::enforceRegistrationPolicy(r, in, "any_method");
    EXPECT_FALSE(checked.accepted);
    EXPECT_EQ(checked.retouch, std::vector<int>{2});
    EXPECT_NE(checked.message.find("fiducial 3 with FRE 0.7 mm"), std::string::npos) << checked.message;
    // The JSON of a refusal never carries a transform.
    const auto j = kernel::registrationJson(checked, "any_method");
    EXPECT_FALSE(j.contains("transform"));
    EXPECT_EQ(j.at("reason"), "poor_fit");
}
