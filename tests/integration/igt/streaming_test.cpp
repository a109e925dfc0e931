// The OpenIGTLink server under load: two clients at 300 Hz for 10 s with a stalled third client,
// reconnection, v3 metadata and STATUS messages, and the latency from pose to client (printed).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <set>
#include <thread>

#include "../../unit/igt/test_util.hpp"
#include "trident/igt/client.hpp"
#include "trident/igt/server.hpp"

using namespace trident;
using namespace trident::igt;
using namespace std::chrono_literals;

namespace {

TrackingFrame liveFrame(std::uint64_t i, ToolStatus handpiece = ToolStatus::OK, CameraStatus right = CameraStatus::OK) {
    TrackingFrame f;
    f.timestamp = now(i);
    f.cameras = {{"left", CameraStatus::OK}, {"middle", CameraStatus::OK}, {"right", right}};
    const double a = 0.001 * static_cast<double>(i);
    ToolPose h;
    h.name = "handpiece";
    h.status = handpiece;
    if (handpiece != ToolStatus::MISSING) {
        h.pose = RigidTransform("handpiece", frames::kTracker, igt_test::pose(a, 0.2, 0.0, {a, 2.0 * a, 900.0}));
    }
    ToolPose r;
    r.name = "reference";
    r.status = ToolStatus::OK;
    r.pose = RigidTransform("reference", frames::kTracker, igt_test::pose(3.0, 0.0, 0.0, {40, 80, 880}));
    f.tools = {h, r};
    return f;
}

// Waits until the server has `n` clients (counting, not timing: gives up after 10 s).
bool waitForClients(const Server& s, std::size_t n) {
    for (int i = 0; i < 1000; ++i) {
        if (s.stats().clients.size() == n) return true;
        std::this_thread::sleep_for(10ms);
    }
    return false;
}

struct Reader {
    std::set<std::uint64_t> frames;  // FrameNumber of every TDATA received
    std::uint64_t transforms = 0;
    std::vector<double> latency_ms;
    std::string error;
};

void readUntil(Client& c, Reader& r, const std::atomic<bool>& producing, std::uint64_t expected) {
    try {
        for (;;) {
            auto m = c.receive(200ms);
            if (!m) {
                if (!producing && r.frames.size() >= expected) return;
                if (!producing) return;  // nothing more is coming
                continue;
            }
            if (m->type == "TDATA") {
                r.frames.insert(std::stoull(m->meta.at("FrameNumber")));
                r.latency_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::system_clock::now() - m->time).count());
            } else if (m->type == "TRANSFORM") {
                ++r.transforms;
            }
        }
    } catch (const std::exception& e) {
        r.error = e.what();
    }
}

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

}  // namespace

TEST(IgtStreaming, TwoClientsGetAtLeast99PercentAt300HzWhileAThirdStalls) {
    ServerOptions o;
    o.port = 0;                    // ephemeral: parallel tests do not collide
    o.send_buffer_bytes = 65536;   // so that the stalled client's socket fills within the run
    Server server(o, {"handpiece", "reference"});
    server.start();
    ASSERT_NE(server.port(), 0);

    Client stalled;  // connected, never reads
    stalled.connect("127.0.0.1", server.port(), 2000ms, 4096);
    Client a, b;
    a.connect("127.0.0.1", server.port(), 2000ms);
    b.connect("127.0.0.1", server.port(), 2000ms);
    ASSERT_TRUE(waitForClients(server, 3));

    const std::uint64_t n = 3000;  // 300 Hz x 10 s
    std::atomic<bool> producing{true};
    Reader ra, rb;
    std::thread ta([&] { readUntil(a, ra, producing, n); });
    std::thread tb([&] { readUntil(b, rb, producing, n); });

    double max_publish_us = 0;
    const auto start = SteadyClock::now();
    for (std::uint64_t i = 0; i < n; ++i) {
        std::this_thread::sleep_until(dueTime(start, i, 300.0));
        const auto t0 = SteadyClock::now();
        server.publish(liveFrame(i));
        max_publish_us = std::max(max_publish_us, std::chrono::duration<double, std::micro>(SteadyClock::now() - t0).count());
    }
    const double elapsed = std::chrono::duration<double>(SteadyClock::now() - start).count();
    std::this_thread::sleep_for(500ms);  // let the last frames arrive
    producing = false;
    ta.join();
    tb.join();
    const auto st = server.stats();

    EXPECT_EQ(ra.error, "");
    EXPECT_EQ(rb.error, "");
    EXPECT_GE(ra.frames.size(), 2970U) << "client A got " << ra.frames.size() << " of " << n;
    EXPECT_GE(rb.frames.size(), 2970U) << "client B got " << rb.frames.size() << " of " << n;
    EXPECT_EQ(st.frames_published, n);
    ASSERT_EQ(st.clients.size(), 3U);
    std::uint64_t stalled_dropped = 0, others_dropped = 0;
    for (const auto& c : st.clients) {
        if (c.frames_dropped > 1000) stalled_dropped = c.frames_dropped;
        else others_dropped += c.frames_dropped;
    }
    EXPECT_GT(stalled_dropped, 0U) << "the stalled client's queue never filled";
    const auto all = [&] {
        std::vector<double> v = ra.latency_ms;
        v.insert(v.end(), rb.latency_ms.begin(), rb.latency_ms.end());
        return v;
    }();
    std::printf("[ figures  ] %llu frames published in %.2f s (%.1f Hz); client A %zu frames (%.2f %%), client B %zu "
                "(%.2f %%); TRANSFORMs A %llu B %llu\n",
                static_cast<unsigned long long>(n), elapsed, static_cast<double>(n) / elapsed, ra.frames.size(),
                100.0 * static_cast<double>(ra.frames.size()) / static_cast<double>(n), rb.frames.size(),
                100.0 * static_cast<double>(rb.frames.size()) / static_cast<double>(n),
                static_cast<unsigned long long>(ra.transforms), static_cast<unsigned long long>(rb.transforms));
    std::printf("[ figures  ] stalled client: %llu frames dropped; A+B dropped %llu; publish() max %.0f us\n",
                static_cast<unsigned long long>(stalled_dropped), static_cast<unsigned long long>(others_dropped),
                max_publish_us);
    std::printf("[ figures  ] latency pose -> client (ms): median %.3f, p99 %.3f, max %.3f over %zu messages\n",
                percentile(all, 0.5), percentile(all, 0.99), percentile(all, 1.0), all.size());
    std::printf("[ figures  ] %s\n", server.statusLine().c_str());
    server.stop();
}

TEST(IgtStreaming, MetadataStatusAndReconnection) {
    ServerOptions o;
    o.port = 0;
    Server server(o, {"handpiece", "reference"});
    server.start();
    Client c;
    c.connect("127.0.0.1", server.port(), 2000ms);
    ASSERT_TRUE(waitForClients(server, 1));

    // 20 frames OK, then the handpiece goes MISSING and the right camera BLOCKED for 20 frames.
    for (std::uint64_t i = 0; i < 40; ++i) {
        server.publish(i < 20 ? liveFrame(i) : liveFrame(i, ToolStatus::MISSING, CameraStatus::BLOCKED));
    }
    std::vector<Message> got;
    std::size_t tdata = 0;
    while (tdata < 40) {
        auto m = c.receive(5000ms);
        ASSERT_TRUE(m) << "timed out after " << tdata << " TDATA";
        if (m->type == "TDATA") ++tdata;
        got.push_back(*m);
    }
    std::vector<Message> statuses, handpiece;
    for (const auto& m : got) {
        EXPECT_EQ(m.header_version, 2);
        if (m.type == "STATUS") statuses.push_back(m);
        if (m.type == "TRANSFORM" && m.device == "handpieceToTracker") handpiece.push_back(m);
    }
    // STATUS: both tools and three cameras when first seen, then the two changes.
    ASSERT_EQ(statuses.size(), 7U);
    std::map<std::string, std::vector<std::string>> by_device;
    for (const auto& s : statuses) {
        ASSERT_TRUE(s.status);
        by_device[s.device].push_back(s.status->error_name);
    }
    EXPECT_EQ(by_device["handpieceToTracker"], (std::vector<std::string>{"OK", "MISSING"}));
    EXPECT_EQ(by_device["rightCamera"], (std::vector<std::string>{"OK", "BLOCKED"}));
    EXPECT_EQ(by_device["referenceToTracker"], (std::vector<std::string>{"OK"}));
    const auto& missing = statuses[5].device == "handpieceToTracker" ? statuses[5] : statuses[6];
    EXPECT_EQ(missing.status->code, status_code::kNotFound);
    EXPECT_EQ(missing.meta.at("ToolStatus"), "MISSING");
    EXPECT_EQ(missing.meta.at("FrameNumber"), "20");
    // TRANSFORM metadata; a MISSING tool is not sent as a TRANSFORM.
    ASSERT_EQ(handpiece.size(), 20U);
    EXPECT_EQ(handpiece[0].meta.at("TransformStatus"), "OK");
    EXPECT_EQ(handpiece[0].meta.at("TransformValid"), "true");
    EXPECT_EQ(handpiece[0].meta.at("ToolStatus"), "OK");
    ASSERT_TRUE(handpiece[5].transform);
    EXPECT_LT((handpiece[5].transform->matrix() - liveFrame(5).tools[0].pose->matrix().matrix()).cwiseAbs().maxCoeff(), 1e-3);
    // TDATA flags the missing tool.
    const auto& last_tdata = *std::find_if(got.rbegin(), got.rend(), [](const Message& m) { return m.type == "TDATA"; });
    EXPECT_EQ(last_tdata.meta.at("handpieceToTrackerTransformValid"), "false");
    EXPECT_EQ(last_tdata.meta.at("handpieceToTrackerTransformStatus"), "MISSING");
    ASSERT_EQ(last_tdata.tracking.size(), 1U);
    EXPECT_EQ(last_tdata.tracking[0].name, "referenceToTracker");

    // The client vanishes; the server notices; frames published meanwhile go nowhere.
    c.close();
    ASSERT_TRUE(waitForClients(server, 0));
    for (std::uint64_t i = 40; i < 50; ++i) server.publish(liveFrame(i, ToolStatus::MISSING, CameraStatus::BLOCKED));
    // It reconnects: the current statuses first, then frames again.
    c.connect("127.0.0.1", server.port(), 2000ms);
    ASSERT_TRUE(waitForClients(server, 1));
    for (std::uint64_t i = 50; i < 60; ++i) server.publish(liveFrame(i));
    std::vector<Message> again;
    tdata = 0;
    while (tdata < 10) {
        auto m = c.receive(5000ms);
        ASSERT_TRUE(m) << "timed out after reconnecting";
        if (m->type == "TDATA") ++tdata;
        again.push_back(*m);
    }
    ASSERT_GE(again.size(), 5U);
    for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(again[i].type, "STATUS") << i;  // snapshot of 2 tools + 3 cameras
    std::map<std::string, std::string> snapshot;
    for (std::size_t i = 0; i < 5; ++i) snapshot[again[i].device] = again[i].status->error_name;
    EXPECT_EQ(snapshot["handpieceToTracker"], "MISSING");
    EXPECT_EQ(snapshot["rightCamera"], "BLOCKED");
    const auto first_tdata = std::find_if(again.begin(), again.end(), [](const Message& m) { return m.type == "TDATA"; });
    EXPECT_EQ(first_tdata->meta.at("FrameNumber"), "50");
    const auto st = server.stats();
    EXPECT_EQ(st.connections, 2U);
    EXPECT_EQ(st.disconnections, 1U);
    server.stop();
}

TEST(IgtStreaming, ProtocolTwoRelativeToAReferenceAndBindingRules) {
    ServerOptions o;
    o.port = 0;
    o.header_version = 1;
    o.reference_tool = "reference";
    Server server(o, {"handpiece", "reference"});
    server.start();
    EXPECT_EQ(server.address(), "127.0.0.1");  // loopback unless configured
    Client c;
    c.connect("127.0.0.1", server.port(), 2000ms);
    ASSERT_TRUE(waitForClients(server, 1));
    const auto f = liveFrame(1);
    server.publish(f);
    std::map<std::string, Message> transforms;
    for (;;) {
        auto m = c.receive(5000ms);
        ASSERT_TRUE(m);
        EXPECT_EQ(m->header_version, 1);
        EXPECT_TRUE(m->meta.empty());
        if (m->type == "TRANSFORM") transforms[m->device] = *m;
        if (m->type == "TDATA") break;
    }
    ASSERT_EQ(transforms.count("handpieceToreference"), 1U);
    ASSERT_EQ(transforms.count("referenceToTracker"), 1U);
    const Eigen::Isometry3d expect = f.tools[1].pose->matrix().inverse() * f.tools[0].pose->matrix();
    EXPECT_LT((transforms["handpieceToreference"].transform->matrix() - expect.matrix()).cwiseAbs().maxCoeff(), 1e-3);
    server.stop();

    // A port in use is refused with the reason; names over 20 characters are refused up front.
    ServerOptions any;
    any.port = 0;
    Server holder(any, {"a"});
    ServerOptions busy;
    holder.start();
    busy.port = holder.port();
    Server second(busy, {"a"});
    EXPECT_THROW(second.start(), std::runtime_error);
    EXPECT_THROW(Server(ServerOptions{}, {"a_very_long_tool_name"}), std::invalid_argument);
    ServerOptions bad_if;
    bad_if.port = 0;
    bad_if.interface_name = "no-such-if0";
    Server s3(bad_if, {"a"});
    EXPECT_THROW(s3.start(), std::runtime_error);
}
