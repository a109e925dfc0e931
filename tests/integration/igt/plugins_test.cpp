// The three plugins through the kernel registry: record with plus_recorder, replay with
// sequence_replay, stream with openigtlink_server; parameters refused with the field named.
#include <gtest/gtest.h>

#include <thread>

#include "../../unit/igt/test_util.hpp"
#include "trident/igt/client.hpp"
#include "trident/igt/sequence_file.hpp"
#include "trident/kernel/plugin_registry.hpp"

using namespace trident;
using namespace std::chrono_literals;

namespace {

const std::filesystem::path kPlugins(TRIDENT_PLUGIN_DIR);

std::vector<ToolDefinition> siteTools() {
    ToolDefinition h{"handpiece", {{0, 0, 0}, {50, 0, 0}, {0, 40, 0}}, Eigen::Vector3d(0, 0, 120), std::nullopt, 0.5};
    ToolDefinition r{"reference", {{0, 0, 0}, {40, 0, 0}, {0, 40, 0}, {40, 40, 5}}, std::nullopt, std::nullopt, 0.5};
    return {h, r};
}

PluginConfig params(const std::string& json, const std::filesystem::path& dir, const std::string& pointer) {
    PluginConfig c;
    c.params_json = json;
    c.source = "site.json";
    c.pointer = pointer;
    c.base_dir = dir;
    c.tools = siteTools();
    return c;
}

kernel::PluginRegistry& registry() {
    static kernel::PluginRegistry* r = [] {
        auto* reg = new kernel::PluginRegistry;  // lives as long as the test process
        for (const char* name : {"openigtlink_server", "plus_recorder", "sequence_replay"}) {
            EXPECT_TRUE(reg->load(kPlugins / (std::string(name) + ".so"))) << name;
        }
        return reg;
    }();
    return *r;
}

std::string configError(const std::function<void()>& f) {
    try {
        f();
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(IgtPlugins, RecordThenReplayThroughTheRegistryReproducesTheRecording) {
    const auto dir = igt_test::tempDir("plugins-rec");
    auto sink = registry().createTrackingSink("plus_recorder");
    sink->configure(params(R"({"file": "session.mha"})", dir, "/sinks/0/params"), siteTools());
    sink->start();
    std::vector<TrackingFrame> recorded;
    const auto t0 = SteadyClock::now();
    for (std::uint64_t i = 0; i < 300; ++i) {
        recorded.push_back(igt_test::streamFrame(i, t0));
        sink->consume(recorded.back());
    }
    sink->stop();
    EXPECT_EQ(sink->statusLine(), "recording session.mha: 300 frames");
    // The file is a PLUS sequence of 300 frames.
    const auto seq = igt::readSequence(dir / "session.mha");
    ASSERT_EQ(seq.frames.size(), 300U);
    EXPECT_EQ(seq.headerValue("TridentSource"), "site.json");
    EXPECT_NEAR(seq.frames[299].timestamp_s, 299 * 0.003333, 1e-9);

    // Replay, as fast as possible.
    auto replay = registry().createTracker("sequence_replay");
    replay->configure(params(R"({"file": "session.mha", "timing": "fast"})", dir, "/tracker/params"), siteTools());
    EXPECT_NEAR(replay->nominalRateHz(), 1.0 / 0.003333, 0.01);
    replay->start();
    for (std::size_t i = 0; i < recorded.size(); ++i) {
        const auto f = replay->nextFrame(100ms);
        ASSERT_TRUE(f) << "frame " << i;
        EXPECT_EQ(f->timestamp.frame_index, i);
        EXPECT_EQ(f->cameras, recorded[i].cameras);
        ASSERT_EQ(f->tools.size(), 2U);
        for (std::size_t k = 0; k < 2; ++k) {
            const auto& a = recorded[i].tools[k];
            const auto& b = f->tools[k];
            EXPECT_EQ(b.name, a.name);
            EXPECT_EQ(b.status, a.status) << "frame " << i;
            ASSERT_EQ(b.pose.has_value(), a.pose.has_value()) << "frame " << i;
            if (a.pose) {
                EXPECT_EQ(b.pose->describe(), a.pose->describe());
                EXPECT_LT((b.pose->matrix().matrix() - a.pose->matrix().matrix()).cwiseAbs().maxCoeff(), 1e-12);
            }
        }
    }
    EXPECT_FALSE(replay->nextFrame(10ms)) << "the recording has ended";
    replay->stop();

    // Recorded timing at double speed, in a loop: frame times keep the recorded spacing / 2 and go on.
    auto looped = registry().createTracker("sequence_replay");
    looped->configure(params(R"({"file": "session.mha", "speed": 2.0, "loop": true})", dir, "/tracker/params"), siteTools());
    looped->start();
    std::optional<TrackingFrame> prev;
    for (std::size_t i = 0; i < 320; ++i) {
        auto f = looped->nextFrame(500ms);
        ASSERT_TRUE(f) << "frame " << i;
        EXPECT_EQ(f->timestamp.frame_index, i);
        if (prev && i % 300 != 0) {
            const double dt = std::chrono::duration<double>(f->timestamp.time - prev->timestamp.time).count();
            EXPECT_NEAR(dt, 0.003333 / 2.0, 1e-6) << "frame " << i;
        }
        if (i >= 300) {
            EXPECT_EQ(f->tools[0].status, recorded[i - 300].tools[0].status);
        }
        prev = f;
    }
}

TEST(IgtPlugins, TheServerSinkStreamsToAClient) {
    const auto dir = igt_test::tempDir("plugins-srv");
    auto sink = registry().createTrackingSink("openigtlink_server");
    sink->configure(params(R"({"port": 0})", dir, "/sinks/0/params"), siteTools());
    sink->start();
    const std::string line = sink->statusLine();
    const std::string prefix = "OpenIGTLink 127.0.0.1:";
    ASSERT_EQ(line.rfind(prefix, 0), 0U) << line;
    ASSERT_NE(line.find(": 0 clients", prefix.size()), std::string::npos) << line;
    const auto port = static_cast<std::uint16_t>(std::stoi(line.substr(prefix.size())));
    ASSERT_NE(port, 0);
    igt::Client c;
    c.connect("127.0.0.1", port, 2000ms);
    for (int i = 0; i < 1000 && sink->statusLine().find(": 1 client,") == std::string::npos; ++i) std::this_thread::sleep_for(10ms);
    for (std::uint64_t i = 0; i < 10; ++i) sink->consume(igt_test::streamFrame(i, SteadyClock::now()));
    std::set<std::string> devices;
    std::size_t tdata = 0;
    while (tdata < 10) {
        auto msg = c.receive(5000ms);
        ASSERT_TRUE(msg);
        tdata += msg->type == "TDATA";
        devices.insert(msg->type + " " + msg->device);
    }
    EXPECT_EQ(devices.count("TRANSFORM handpieceToTracker"), 1U);
    EXPECT_EQ(devices.count("TRANSFORM referenceToTracker"), 1U);
    EXPECT_EQ(devices.count("TDATA Tracker"), 1U);
    EXPECT_EQ(devices.count("STATUS rightCamera"), 1U);
    sink->stop();
}

TEST(IgtPlugins, ParametersAreRefusedNamingTheField) {
    const auto dir = igt_test::tempDir("plugins-err");
    const auto sinkError = [&](const std::string& plugin, const std::string& json) {
        return configError([&] {
            registry().createTrackingSink(plugin)->configure(params(json, dir, "/sinks/0/params"), siteTools());
        });
    };
    const auto trackerError = [&](const std::string& json) {
        return configError([&] {
            registry().createTracker("sequence_replay")->configure(params(json, dir, "/tracker/params"), siteTools());
        });
    };
    EXPECT_EQ(sinkError("openigtlink_server", R"({"port": 70000})").rfind("site.json: /sinks/0/params/port: ", 0), 0U)
        << sinkError("openigtlink_server", R"({"port": 70000})");
    EXPECT_EQ(sinkError("openigtlink_server", R"({"reference": "jaw"})"),
              "site.json: /sinks/0/params/reference: 'jaw' is not a tool of the site (tools: handpiece, reference)");
    EXPECT_EQ(sinkError("openigtlink_server", R"({"protocol": 4})").rfind("site.json: /sinks/0/params/protocol: ", 0), 0U);
    EXPECT_EQ(sinkError("openigtlink_server", R"({"prot": 3})").rfind("site.json: /sinks/0/params/prot: unknown key", 0), 0U);
    EXPECT_EQ(sinkError("openigtlink_server", R"({"tracker_name": "AVeryLongTrackerName1"})"),
              "site.json: /sinks/0/params/tracker_name: expected 1 to 20 characters (an OpenIGTLink device name), got "
              "'AVeryLongTrackerName1'");
    EXPECT_EQ(sinkError("plus_recorder", R"({"file": "rec.txt"})"),
              "site.json: /sinks/0/params/file: expected a .mha or .mhd file name, got '" + (dir / "rec.txt").string() + "'");
    EXPECT_EQ(sinkError("plus_recorder", R"({})").rfind("site.json: /sinks/0/params/file: ", 0), 0U);
    igt_test::writeText(dir / "exists.mha", "x");
    EXPECT_EQ(sinkError("plus_recorder", R"({"file": "exists.mha"})"),
              "site.json: /sinks/0/params/file: " + (dir / "exists.mha").string() +
                  " exists; set \"overwrite\": true to replace it");
    EXPECT_EQ(trackerError(R"({"file": "exists.mha", "timing": "slow"})"),
              "site.json: /tracker/params/timing: expected \"original\" (recorded timestamps) or \"fast\" (as fast as "
              "possible), got \"slow\"");
    // The file's own error, with its line, under the field.
    EXPECT_EQ(trackerError(R"({"file": "exists.mha"})"),
              "site.json: /tracker/params/file: " + (dir / "exists.mha").string() +
                  ":1: expected a \"Key = Value\" line, got \"x\"");
    {
        igt::SequenceWriter w(dir / "stylus.mha");
        igt::SequenceFrame f;
        f.transforms["StylusToTracker"] = igt::SequenceTransform{};
        w.append(f);
    }
    EXPECT_EQ(trackerError(R"({"file": "stylus.mha"})"),
              "site.json: /tracker/params/file: " + (dir / "stylus.mha").string() +
                  " has no transform handpieceToTracker (it has: StylusToTracker)");
    // Mapping the file's transforms onto the site's tools.
    EXPECT_EQ(trackerError(R"({"file": "stylus.mha", "tools": {"handpiece": "StylusToTracker"}})"),
              "site.json: /tracker/params/tools: the site's tool 'reference' has no transform here");
}
