// The clinical app's tracking service as a view of the navigation engine: with a site that has an
// OpenIGTLink sink, a 3D Slicer-like client receives the app's poses with their status, and the session
// log of a navigation started from the app replays with no differing value.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "../../unit/test_files.hpp"
#include "wait_for.hpp"
#include "trident/gui/tracking_service.hpp"
#include "trident/igt/client.hpp"
#include "trident/kernel/site_config.hpp"
#include "trident/navigation/session_log.hpp"

using namespace std::chrono_literals;
using nlohmann::json;
using namespace trident;
using trident::test::waitFor;

namespace {

const std::filesystem::path kSource = TRIDENT_SOURCE_DIR;

kernel::SiteConfig igtSite(const test::TempDir& dir) {
    std::ifstream in(kSource / "resources" / "sites" / "qa_gui.json");
    json site = json::parse(in);
    for (auto& t : site["tools"]) t = (kSource / "resources" / "sites" / t.get<std::string>()).lexically_normal().string();
    site["plugins"] = {{"dirs", {TRIDENT_PLUGIN_DIR}}};
    site["logging"] = {{"dir", (dir.path() / "logs").string()}};
    site["sinks"] = json::array({{{"plugin", "openigtlink_server"}, {"params", {{"port", 0}}}}});
    return kernel::loadSiteConfig(dir.write("site.json", site.dump(2)));
}

}  // namespace

TEST(TrackingServiceView, StreamsToTheSitesOpenIgtLinkSinkAndWritesAReplayableSessionLog) {
    test::TempDir dir;
    const auto site = igtSite(dir);
    gui::TrackingService tracking(site);
    ASSERT_TRUE(tracking.start()) << tracking.lastError();
    std::uint16_t port = 0;
    ASSERT_TRUE(waitFor([&] {
        const auto s = tracking.snapshot();
        const std::string prefix = "OpenIGTLink 127.0.0.1:";
        for (const auto& k : s.sinks) {
            if (k.running && k.status_line.rfind(prefix, 0) == 0) {
                port = static_cast<std::uint16_t>(std::stoi(k.status_line.substr(prefix.size())));
            }
        }
        return port != 0;
    }));
    igt::Client client;
    client.connect("127.0.0.1", port, 2000ms);
    int poses = 0;
    bool status = false;
    for (int i = 0; i < 1000 && (poses < 10 || !status); ++i) {
        const auto msg = client.receive(2000ms);
        ASSERT_TRUE(msg);
        if (msg->type == "TRANSFORM" && msg->device == "handpieceToTracker" && msg->transform) {
            EXPECT_EQ(msg->meta.at("ToolStatus"), "OK");
            ++poses;
        }
        status = status || (msg->type == "STATUS" && msg->device == "handpieceToTracker");
    }
    EXPECT_GE(poses, 10);
    EXPECT_TRUE(status);

    // Navigating from the app: every frame into the session log, which replays exactly.
    InstrumentModel m;
    m.name = "handpiece";
    m.tool = "handpiece";
    m.tip_mm = {0.0, -25.0, -140.0};
    m.axis = Eigen::Vector3d(0.0, 0.17, -0.985).normalized();
    m.drill_model_to_tool = RigidTransform(frames::kDrillModel, "handpiece");
    navigation::NavigatorOptions o;
    o.stale_after_ms = tracking.staleAfterMs();
    const auto log = navigation_engine::newSessionLogPath(dir.path() / "case");
    tracking.setNavigator(std::make_unique<navigation::Navigator>(m, RigidTransform(frames::kReference, frames::kImage),
                                                                  navigation::PlannedAxis{{0, 0, 0}, {0, 0, 8}}, o,
                                                                  &tracking.session().events()),
                          log);
    EXPECT_TRUE(tracking.navigating());
    EXPECT_EQ(tracking.sessionLog(), log);
    ASSERT_TRUE(waitFor([&] {
        const auto s = tracking.snapshot();
        return s.navigation && s.navigation->state == navigation::GuidanceState::VALID;
    }));
    std::this_thread::sleep_for(500ms);
    tracking.setNavigator(nullptr);
    const auto replayed = navigation::replay(navigation::readSessionLog(log));
    EXPECT_GT(replayed.frames, 20);
    EXPECT_EQ(replayed.mismatches, 0);
    tracking.stop();
}
