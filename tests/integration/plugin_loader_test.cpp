// The loader's refusal cases, each with its own message, and plugin objects that keep their library.
#include <gtest/gtest.h>

#include <filesystem>

#include "../unit/test_files.hpp"
#include "trident/kernel/plugin_registry.hpp"
#include "trident/kernel/session.hpp"
#include "trident/kernel/sha256.hpp"

namespace fs = std::filesystem;
using namespace trident;
using namespace trident::kernel;

namespace {

const fs::path kFixtures = TRIDENT_FIXTURE_PLUGIN_DIR;

std::string refusalOf(const fs::path& file, const LoadPolicy& policy = {}) {
    PluginRegistry r;
    EXPECT_FALSE(r.load(file, policy)) << file;
    if (r.refused().size() != 1) return "<not refused>";
    EXPECT_EQ(r.refused()[0].file, file);
    return r.refused()[0].reason;
}

}  // namespace

TEST(PluginLoader, LoadsAWellFormedPluginWithItsManifest) {
    PluginRegistry r;
    ASSERT_TRUE(r.load(kFixtures / "good_fixture.so"));
    const LoadedPlugin* p = r.find("good_fixture");
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(p->manifest.version, "1.0.0");
    EXPECT_EQ(p->manifest.abi_version, kPluginAbiVersion);
    ASSERT_EQ(p->kinds.size(), 1u);
    EXPECT_EQ(p->kinds[0], PluginKind::Tracker);
}

TEST(PluginLoader, RefusesAFileThatIsNotASharedLibrary) {
    EXPECT_EQ(refusalOf(kFixtures / "not_a_library.so"), "not a shared library (no ELF header)");
}

TEST(PluginLoader, RefusesALibraryWithoutTheTridentEntryPoints) {
    const auto why = refusalOf(kFixtures / "no_entry_points.so");
    EXPECT_NE(why.find("not a Trident plugin"), std::string::npos) << why;
    EXPECT_NE(why.find("trident_plugin_abi_version"), std::string::npos) << why;
}

TEST(PluginLoader, RefusesAnAbiMismatch) {
    const auto why = refusalOf(kFixtures / "wrong_abi.so");
    EXPECT_NE(why.find("plugin ABI version " + std::to_string(kPluginAbiVersion + 41)), std::string::npos) << why;
    EXPECT_NE(why.find("expects " + std::to_string(kPluginAbiVersion)), std::string::npos) << why;
}

TEST(PluginLoader, RefusesADuplicatePluginName) {
    PluginRegistry r;
    r.scan({kFixtures, kFixtures / "duplicate"}, {{"good_fixture"}, {}, false});
    ASSERT_EQ(r.loaded().size(), 1u);
    EXPECT_EQ(r.loaded()[0].file, kFixtures / "good_fixture.so");
    ASSERT_EQ(r.refused().size(), 1u);
    EXPECT_EQ(r.refused()[0].file, kFixtures / "duplicate" / "good_fixture.so");
    EXPECT_NE(r.refused()[0].reason.find("duplicate plugin name 'good_fixture'"), std::string::npos);
}

TEST(PluginLoader, RefusesAHashMismatchAndAcceptsTheRightHash) {
    const fs::path file = kFixtures / "good_fixture.so";
    const std::string wrong(64, 'a');
    const auto why = refusalOf(file, {{}, {{"good_fixture", wrong}}, false});
    EXPECT_NE(why.find("SHA-256 mismatch: the site pins " + wrong), std::string::npos) << why;
    EXPECT_NE(why.find(sha256File(file)), std::string::npos) << why;

    PluginRegistry r;
    EXPECT_TRUE(r.load(file, {{}, {{"good_fixture", sha256File(file)}}, false}));
    EXPECT_EQ(r.loaded()[0].sha256, sha256File(file));
}

TEST(PluginLoader, PinnedOnlyRefusesUnpinnedPlugins) {
    const auto why = refusalOf(kFixtures / "good_fixture.so", {{}, {}, true});
    EXPECT_NE(why.find("not pinned"), std::string::npos) << why;
}

TEST(PluginLoader, RefusesADescriptorThatThrowsOrAMismatchedName) {
    EXPECT_NE(refusalOf(kFixtures / "descriptor_throws.so").find("descriptor threw: fixture: descriptor failure"),
              std::string::npos);
    EXPECT_NE(refusalOf(kFixtures / "name_mismatch.so").find("manifest name 'some_other_name' does not match"),
              std::string::npos);
}

TEST(PluginLoader, ScanSkipsPluginsTheSiteDoesNotList) {
    PluginRegistry r;
    r.scan({kFixtures}, {{"good_fixture", "wrong_abi"}, {}, false});
    EXPECT_EQ(r.loaded().size(), 1u);
    EXPECT_EQ(r.refused().size(), 1u);  // wrong_abi; the others were not even opened
}

TEST(PluginLoader, ScanOfTheFixtureFolderSurvivesEveryBrokenPlugin) {
    PluginRegistry r;
    r.scan({kFixtures});
    std::vector<std::string> names;
    for (const auto& p : r.loaded()) names.push_back(p.manifest.name);
    EXPECT_EQ(names,
              (std::vector<std::string>{"good_fixture", "lax_registration", "throws_on_configure", "throws_on_create"}));
    EXPECT_EQ(r.refused().size(), 5u);  // descriptor_throws, name_mismatch, no_entry_points, not_a_library, wrong_abi
}

TEST(PluginLoader, FactoryErrorsAreReportedWithThePluginName) {
    PluginRegistry r;
    r.scan({kFixtures});
    try {
        r.createTracker("throws_on_create");
        FAIL() << "expected PluginError";
    } catch (const PluginError& e) {
        EXPECT_NE(std::string(e.what()).find("'throws_on_create' failed to create its tracker: fixture: no device"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_THROW(r.createVolumeSource("good_fixture"), PluginError);
    try {
        r.createTracker("wrong_abi");
        FAIL() << "expected PluginError";
    } catch (const PluginError& e) {
        EXPECT_NE(std::string(e.what()).find("was refused: plugin ABI version"), std::string::npos) << e.what();
    }
}

TEST(PluginLoader, ObjectsKeepTheirLibraryLoadedAfterTheRegistryIsGone) {
    std::shared_ptr<TrackerDevice> tracker;
    {
        PluginRegistry r;
        ASSERT_TRUE(r.load(kFixtures / "good_fixture.so"));
        tracker = r.createTracker("good_fixture");
    }
    tracker->configure({}, {});
    tracker->start();
    auto f1 = tracker->nextFrame(std::chrono::milliseconds(10));
    auto f2 = tracker->nextFrame(std::chrono::milliseconds(10));
    ASSERT_TRUE(f1 && f2);
    EXPECT_EQ(f2->timestamp.frame_index, f1->timestamp.frame_index + 1);
    tracker->stop();
}

TEST(Session, APluginThatThrowsWhileConfiguredIsReportedAndSkipped) {
    trident::test::TempDir dir;
    const auto site = dir.write("site.json", R"({"site": "t", "plugins": {"dirs": [")" + kFixtures.string() +
                                                 R"("]}, "tracker": {"plugin": "throws_on_configure"}})");
    Session session(loadSiteConfig(site));
    std::vector<Event> events;
    session.events().subscribe([&](const Event& e) { events.push_back(e); });
    const auto opened = session.openTracker();
    EXPECT_FALSE(opened.tracker);
    EXPECT_FALSE(opened.bad_config);
    EXPECT_NE(opened.error.find("failed while being configured: fixture: the device refuses"), std::string::npos)
        << opened.error;
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].severity, Severity::Alarm);
}
