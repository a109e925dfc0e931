// The implant_planner plugin through the registry: kind, configuration, checks.
#include <gtest/gtest.h>

#include "../test_files.hpp"
#include "block_volume.hpp"
#include "trident/kernel/plugin_registry.hpp"
#include "trident/planning/anatomy.hpp"
#include "trident/planning/plan.hpp"

namespace pl = trident::planning;

namespace {

trident::PluginConfig params(const std::string& json, const std::filesystem::path& base) {
    trident::PluginConfig c;
    c.params_json = json;
    c.source = "site.json";
    c.pointer = "/planner/params";
    c.base_dir = base;
    return c;
}

}  // namespace

TEST(ImplantPlannerPlugin, LoadsAsAPlannerAndChecksWithItsAnatomyAndMargins) {
    trident::kernel::PluginRegistry registry;
    const auto file = std::filesystem::path(TRIDENT_PLUGIN_DIR) / "implant_planner.so";
    ASSERT_TRUE(registry.load(file)) << (registry.refused().empty() ? "" : registry.refused()[0].reason);
    const auto* loaded = registry.find("implant_planner");
    ASSERT_NE(loaded, nullptr);
    ASSERT_EQ(loaded->kinds, std::vector<trident::PluginKind>{trident::PluginKind::Planner});

    trident::test::TempDir dir;
    pl::Anatomy a;
    a.nerve_canal_mm = {{0, -15, trident::test::kCanalZ}, {0, 15, trident::test::kCanalZ}};
    a.nerve_canal_radius_mm = trident::test::kCanalRadius;
    dir.write("anatomy.json", pl::anatomyToJson(a).dump());

    const auto v = trident::test::boneBlock();
    pl::ImplantLibraryEntry e;
    e.spec = {"Generic bone-level", "GBL-4.1x10", 4.1, 10.0};
    const auto plan = pl::makePlan(v, e, {0, 0, 0}, {0, 0, -1});

    auto planner = registry.createPlanner("implant_planner");
    planner->configure(params(R"({"anatomy": "anatomy.json"})", dir.path()));
    auto checked = planner->check(v, plan);
    ASSERT_NE(pl::findFinding(checked, "nerve_distance"), nullptr);
    EXPECT_NEAR(pl::findFinding(checked, "nerve_distance")->value, 2.8, 1e-6);
    EXPECT_EQ(pl::findFinding(checked, "nerve_distance")->severity, "info");

    planner->configure(params(R"({"anatomy": "anatomy.json", "margins": {"nerve_mm": 3.5}})", dir.path()));
    checked = planner->check(v, plan);
    EXPECT_EQ(pl::findFinding(checked, "nerve_distance")->severity, "warning");

    try {
        planner->configure(params(R"({"margins": {"nerve": 1}})", dir.path()));
        FAIL() << "an unknown margin was accepted";
    } catch (const trident::ConfigError& err) {
        EXPECT_NE(std::string(err.what()).find("site.json: /planner/params/margins/nerve: unknown key"),
                  std::string::npos)
            << err.what();
    }
    try {
        planner->configure(params(R"({"anatomy": "missing.json"})", dir.path()));
        FAIL() << "a missing anatomy file was accepted";
    } catch (const trident::ConfigError& err) {
        EXPECT_NE(std::string(err.what()).find("/planner/params/anatomy"), std::string::npos) << err.what();
        EXPECT_NE(std::string(err.what()).find("missing.json: file not found"), std::string::npos) << err.what();
    }
}
