// The genicam_cameras frame source against three Aravis fake GigE Vision cameras that serve frames
// rendered by Trident's image simulator. Each camera lives in its own network namespace, joined to
// the test's namespace by a veth pair on a bridge (GigE Vision discovery is a broadcast, which
// loopback does not carry). The plugins are loaded and joined as `trident run` does: the
// trinocular tracker runs on the frames that came over GigE Vision.
//
// Needs root and `ip netns` (CI runs as root on Debian 12); skips with the reason otherwise.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "../../unit/test_files.hpp"
#include "trident/config/tool_file.hpp"
#include "trident/image_simulation/scene.hpp"
#include "trident/kernel/plugin_registry.hpp"
#include "trident/sdk/sdk.hpp"

using namespace std::chrono_literals;
using trident::CameraStatus;
using trident::ToolStatus;

namespace {

// The scene's motion repeats every 3 s (scene.json: pivot period_s 3): at 10 Hz the fake cameras
// pre-render 30 frames each and serve them from memory, so a loaded CI machine keeps up.
constexpr double kRateHz = 10.0;
constexpr int kCycleFrames = 30;

const std::array<std::string, 3> kCameras = {"left", "middle", "right"};
const std::array<std::string, 3> kSerials = {"TRIDENT-L", "TRIDENT-M", "TRIDENT-R"};

int run(const std::string& cmd) {
    const int rc = std::system((cmd + " >/dev/null 2>&1").c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// Three camera namespaces on a bridge in a host namespace, which this process joins.
class FakeRig {
public:
    FakeRig() : prefix_("trgv" + std::to_string(getpid())) {}
    ~FakeRig() {
        for (int k = 0; k < 3; ++k) kill(k);
        for (int k = 0; k < 3; ++k) run("ip netns del " + camNs(k));
        run("ip netns del " + hostNs());
    }

    std::string hostNs() const { return prefix_ + "h"; }
    std::string camNs(int k) const { return prefix_ + "c" + std::to_string(k); }
    static std::string address(int k) { return "10.213.0." + std::to_string(11 + k); }

    // Empty on success, else why the rig cannot be built here.
    std::string up() {
        if (geteuid() != 0) return "needs root to create network namespaces";
        if (run("ip -V") != 0) return "the ip tool (iproute2) is not installed";
        if (run("ip netns add " + hostNs()) != 0) return "ip netns add failed (network namespaces unavailable)";
        const std::string h = "ip -n " + hostNs() + " ";
        if (run(h + "link set lo up") != 0 || run(h + "link add br0 type bridge") != 0 ||
            run(h + "addr add 10.213.0.1/24 dev br0") != 0 || run(h + "link set br0 up") != 0)
            return "cannot create a bridge in a network namespace";
        for (int k = 0; k < 3; ++k) {
            const std::string c = "ip -n " + camNs(k) + " ";
            const std::string v = "v" + std::to_string(k);
            if (run("ip netns add " + camNs(k)) != 0 ||
                run(h + "link add " + v + " type veth peer name eth0 netns " + camNs(k)) != 0 ||
                run(h + "link set " + v + " master br0") != 0 || run(h + "link set " + v + " up") != 0 ||
                run(c + "addr add " + address(k) + "/24 dev eth0") != 0 || run(c + "link set eth0 up") != 0 ||
                run(c + "link set lo up") != 0)
                return "cannot create a veth pair between network namespaces";
        }
        const int fd = open(("/run/netns/" + hostNs()).c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0 || setns(fd, CLONE_NEWNET) != 0) return "cannot join the host network namespace";
        close(fd);
        return {};
    }

    void start(int k, const std::string& scene) {
        const pid_t pid = fork();
        if (pid == 0) {
            const std::string ns = camNs(k), rate = std::to_string(kRateHz), cycle = std::to_string(kCycleFrames);
            execlp("ip", "ip", "netns", "exec", ns.c_str(), GENICAM_FAKE_CAMERA, "--interface", "eth0", "--serial",
                   kSerials[k].c_str(), "--camera", kCameras[k].c_str(), "--scene", scene.c_str(), "--rate", rate.c_str(),
                   "--cycle", cycle.c_str(), static_cast<char*>(nullptr));
            _exit(127);
        }
        pids_[k] = pid;
    }

    // SIGKILL: the camera vanishes without a goodbye, like a cable pulled.
    void kill(int k) {
        if (pids_[k] <= 0) return;
        ::kill(pids_[k], SIGKILL);
        waitpid(pids_[k], nullptr, 0);
        pids_[k] = 0;
    }

    bool alive(int k) const { return pids_[k] > 0 && waitpid(pids_[k], nullptr, WNOHANG) == 0; }

private:
    std::string prefix_;
    std::array<pid_t, 3> pids_{};
};

double rotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
    return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle() * 180.0 / M_PI;
}

class GenicamRig : public ::testing::Test {
protected:
    void SetUp() override {
#ifdef TRIDENT_UNDER_SANITIZERS
        // Three cameras streaming rendered 2048x1088 frames in real time cannot keep their frame slots on two
        // cores at the sanitizers' slowdown; the assembler and settings run under them in genicam_test.
        GTEST_SKIP() << "the real-time GigE Vision rig is not run under the sanitizers";
#endif
        const std::string why = rig_.up();
        if (!why.empty()) GTEST_SKIP() << "GigE Vision fake-camera rig unavailable: " << why;
        scene_ = trident::image_simulation::loadScene(GENICAM_SCENE);
        for (int k = 0; k < 3; ++k) rig_.start(k, GENICAM_SCENE);

        registry_.scan({TRIDENT_PLUGIN_DIR}, {{"genicam_cameras", "trinocular_nir_tracker"}, {}, false});
        for (const auto& r : registry_.refused()) ADD_FAILURE() << r.file << ": " << r.reason;
        tools_ = {trident::config::loadToolFile(std::string(TRIDENT_SOURCE_DIR) + "/resources/tools/handpiece_t.json"),
                  trident::config::loadToolFile(std::string(TRIDENT_SOURCE_DIR) + "/resources/tools/reference_jaw.json")};
        stats_file_ = tmp_.path() / "genicam-stats.json";

        nlohmann::json source = {
            {"cameras",
             {{{"name", "left"}, {"serial", kSerials[0]}},
              {{"name", "middle"}, {"address", FakeRig::address(1)}},
              {{"name", "right"}, {"serial", kSerials[2]}}}},
            {"pixel_format", "Mono8"},
            {"exposure_us", 2000},
            {"gain_db", 0},
            {"rate_hz", kRateHz},
            // Aravis 0.8.26's fake camera accepts TriggerMode On / TriggerSource Line0 but then sends no
            // frames (it has no line), so the fakes free-run on the same wall-clock grid, like a shared
            // trigger, or are triggered by the host (TriggerSource Software).
            {"trigger", {{"mode", trigger_mode_}}},
            {"timestamps", "shared"},
            // A fake camera stamps a frame when its thread wakes up: on a loaded machine that is a few
            // ms late. The image is the same (it is chosen by the 100 ms slot), so group loosely.
            {"tolerance_ms", 10.0},
            {"stall_timeout_ms", 3000},
            {"reconnect_interval_ms", 300},
            {"statistics_file", stats_file_.string()}};
        trident::PluginConfig sc;
        sc.params_json = source.dump();
        sc.source = "genicam_rig_test";
        sc.pointer = "/frame_source/params";
        sc.base_dir = tmp_.path();
        sc.tools = tools_;
        source_ = registry_.createFrameSource("genicam_cameras");
        source_->configure(sc);

        nlohmann::json tracker = {{"calibration", std::string(TRIDENT_SOURCE_DIR) + "/resources/calibration/simulated_rig.json"},
                                  {"mode", "roi"},
                                  {"desync_tolerance_ms", 20.0},
                                  {"rate_hz", kRateHz}};
        trident::PluginConfig tc = sc;
        tc.params_json = tracker.dump();
        tc.pointer = "/tracker/params";
        tracker_ = registry_.createTracker("trinocular_nir_tracker");
        tracker_->configure(tc, tools_);
        ASSERT_NE(tracker_->imageTracker(), nullptr);
        tracker_->imageTracker()->attachFrameSource(source_);
        tracker_->start();
    }

    void TearDown() override {
        if (tracker_) tracker_->stop();
        tracker_.reset();
        source_.reset();
    }

    // Frames until `done` says so or `limit` passes; returns whether `done` was reached.
    template <class Done>
    bool runUntil(std::chrono::seconds limit, Done done) {
        const auto end = std::chrono::steady_clock::now() + limit;
        while (std::chrono::steady_clock::now() < end) {
            auto f = tracker_->nextFrame(100ms);
            if (!f) continue;
            ++frames_;
            std::string key;
            for (const auto& c : kCameras) key += c + "=" + std::string(trident::toString(camera(*f, c))) + " ";
            for (const auto& t : f->tools) key += t.name + "=" + std::string(trident::toString(t.status)) + " ";
            ++seen_[key];
            if (done(*f)) return true;
        }
        return false;
    }

    // Position (mm) and rotation (deg) error of a tracked pose against the scene's truth, at the
    // simulation frame that matches best near the frame's time. The fake cameras render frame n of
    // the scene for the instant n / rate on the wall clock; the frame time is that instant on the
    // steady clock plus the shortest render-and-transfer delay, so the truth is a few frames back.
    struct Match {
        double position_mm = 1e9, rotation_deg = 1e9;
        std::int64_t index = 0;
    };
    Match compare(const trident::TrackingFrame& f, const std::string& tool) const {
        Match best;
        const auto* pose = findPose(f, tool);
        if (!pose || !pose->pose) return best;
        const auto real_minus_steady = std::chrono::system_clock::now().time_since_epoch() -
                                       std::chrono::steady_clock::now().time_since_epoch();
        const double t_s = std::chrono::duration<double>(f.timestamp.time.time_since_epoch() + real_minus_steady).count();
        const auto guess = static_cast<std::int64_t>(std::llround(t_s * kRateHz));
        // The whole cycle before the guess: the motion repeats every kCycleFrames frames, and no
        // pose repeats within a cycle.
        for (std::int64_t n = guess - kCycleFrames + 2; n <= guess + 1; ++n) {
            const auto placed = scene_.placed(static_cast<std::uint64_t>(n));
            for (const auto& p : placed) {
                if (p.tool.name != tool) continue;
                const double dp = (p.pose.translation() - pose->pose->matrix().translation()).norm();
                if (dp < best.position_mm) best = {dp, rotationErrorDeg(p.pose, pose->pose->matrix()), n};
            }
        }
        return best;
    }

    static const trident::ToolPose* findPose(const trident::TrackingFrame& f, const std::string& tool) {
        for (const auto& t : f.tools)
            if (t.name == tool) return &t;
        return nullptr;
    }
    static ToolStatus status(const trident::TrackingFrame& f, const std::string& tool) {
        const auto* p = findPose(f, tool);
        return p ? p->status : ToolStatus::MISSING;
    }
    static CameraStatus camera(const trident::TrackingFrame& f, const std::string& name) {
        const auto it = f.cameras.find(name);
        return it == f.cameras.end() ? CameraStatus::MISSING : it->second;
    }
    static bool allCamerasOk(const trident::TrackingFrame& f) {
        for (const auto& c : kCameras)
            if (camera(f, c) != CameraStatus::OK) return false;
        return true;
    }

    nlohmann::json statistics() {
        // The plugin rewrites the file once a second while frames are grabbed.
        runUntil(2s, [](const auto&) { return false; });
        std::ifstream in(stats_file_);
        nlohmann::json j;
        if (in) in >> j;
        return j;
    }

    // Tracks both tools from 60 sets with every camera OK and checks them against the truth, and the
    // statistics of the rig.
    void expectTracksTheToolsAgainstTheTruth();

    std::string trigger_mode_ = "free_run";
    FakeRig rig_;
    trident::test::TempDir tmp_;
    trident::image_simulation::Scene scene_;
    trident::kernel::PluginRegistry registry_;
    std::vector<trident::ToolDefinition> tools_;
    std::filesystem::path stats_file_;
    std::shared_ptr<trident::FrameSource> source_;
    std::shared_ptr<trident::TrackerDevice> tracker_;
    int frames_ = 0;
    std::map<std::string, int> seen_;  // how often each combination of statuses was seen

    std::string seen() const {
        std::string out;
        for (const auto& [k, n] : seen_) out += "\n  " + std::to_string(n) + "x " + k;
        return out;
    }
};

// The host triggers the cameras (TriggerSource Software) instead of them free-running.
class GenicamRigSoftwareTrigger : public GenicamRig {
protected:
    void SetUp() override {
        trigger_mode_ = "software";
        GenicamRig::SetUp();
    }
};

TEST_F(GenicamRig, TracksTheSimulatedToolsFromFramesThatCameOverGigEVision) { expectTracksTheToolsAgainstTheTruth(); }

TEST_F(GenicamRigSoftwareTrigger, TracksTheSimulatedToolsFromSoftwareTriggeredCameras) {
    expectTracksTheToolsAgainstTheTruth();
}

void GenicamRig::expectTracksTheToolsAgainstTheTruth() {
    int checked = 0;
    double worst_handpiece = 0.0, worst_reference = 0.0, worst_rotation = 0.0;
    std::map<std::int64_t, int> index_offsets;  // best-matching scene frame - trigger index
    const bool enough = runUntil(60s, [&](const trident::TrackingFrame& f) {
        if (!allCamerasOk(f) || status(f, "handpiece") != ToolStatus::OK || status(f, "reference") != ToolStatus::OK)
            return false;
        const auto hp = compare(f, "handpiece"), ref = compare(f, "reference");
        worst_handpiece = std::max(worst_handpiece, hp.position_mm);
        worst_rotation = std::max(worst_rotation, hp.rotation_deg);
        worst_reference = std::max(worst_reference, ref.position_mm);
        ++index_offsets[((hp.index - static_cast<std::int64_t>(f.timestamp.frame_index)) % kCycleFrames + kCycleFrames) %
                        kCycleFrames];
        return ++checked >= 60;
    });
    ASSERT_TRUE(enough) << "only " << checked << " of " << frames_ << " frames had every camera and tool OK; seen:" << seen();
    // The tracked poses are the simulation's ground truth at the frames' instant.
    EXPECT_LT(worst_handpiece, 0.5) << "mm, handpiece origin";
    EXPECT_LT(worst_rotation, 0.5) << "deg, handpiece orientation";
    EXPECT_LT(worst_reference, 0.3) << "mm, reference origin";
    // Free-running on the wall-clock grid, trigger indices count real exposures: the scene frame that
    // matches is a fixed offset from them (modulo the cycle). A camera that misses a host-sent software
    // trigger does not count it, so there the offset may step; the poses above are what must hold.
    if (trigger_mode_ == "free_run") {
        int most = 0;
        for (const auto& [offset, n] : index_offsets) most = std::max(most, n);
        EXPECT_GE(most, checked * 8 / 10) << "trigger index and scene frame drift apart";
    }

    const auto stats = statistics();
    ASSERT_TRUE(stats.contains("cameras")) << stats_file_;
    EXPECT_GE(stats["sets"]["delivered"].get<int>(), 60);
    for (const auto& c : stats["cameras"]) {
        EXPECT_EQ(c["state"], "streaming") << c.dump();
        EXPECT_GE(c["frames"]["delivered"].get<int>(), 60) << c.dump();
        EXPECT_GE(c["connects"].get<int>(), 1) << c.dump();
        EXPECT_LE(c["skew_ms"]["max"].get<double>(), 10.0) << c.dump();
    }
    std::cout << "[ stats    ] " << stats.dump() << "\n";
    // The same figures reach the shell through the tracker (what `trident run` prints).
    const auto shell = tracker_->imageTracker()->cameraStatistics();
    ASSERT_EQ(shell.size(), 3u);
    for (const auto& c : shell) {
        EXPECT_EQ(c.state, "streaming") << c.camera;
        EXPECT_GE(c.frames_delivered, 60u) << c.camera;
        EXPECT_LE(c.frames_delivered, c.frames_received) << c.camera;
    }
}

TEST_F(GenicamRig, AKilledCameraIsReportedMissingAndPickedUpAgainWhenItReturns) {
    ASSERT_TRUE(runUntil(60s, [&](const auto& f) {
        return allCamerasOk(f) && status(f, "handpiece") == ToolStatus::OK;
    })) << "the rig never tracked with all three cameras; seen:" << seen();

    rig_.kill(2);
    const auto killed = std::chrono::steady_clock::now();
    int degraded_ok = 0;
    ASSERT_TRUE(runUntil(30s, [&](const trident::TrackingFrame& f) {
        if (camera(f, "right") != CameraStatus::MISSING) return false;
        EXPECT_EQ(camera(f, "left"), CameraStatus::OK);
        EXPECT_EQ(camera(f, "middle"), CameraStatus::OK);
        if (status(f, "handpiece") == ToolStatus::DEGRADED && compare(f, "handpiece").position_mm < 1.0) ++degraded_ok;
        return degraded_ok >= 5;
    })) << "the killed camera was not reported MISSING with two-camera tracking going on; seen:" << seen();
    const double missing_after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();

    rig_.start(2, GENICAM_SCENE);
    const auto restarted = std::chrono::steady_clock::now();
    ASSERT_TRUE(runUntil(60s, [&](const auto& f) {
        return allCamerasOk(f) && status(f, "handpiece") == ToolStatus::OK && compare(f, "handpiece").position_mm < 0.5;
    })) << "the camera was not picked up again; seen:" << seen();
    const double back_after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - restarted).count();

    const auto stats = statistics();
    ASSERT_TRUE(stats.contains("cameras")) << stats_file_;
    const auto& right = stats["cameras"][2];
    EXPECT_EQ(right["name"], "right");
    EXPECT_EQ(right["state"], "streaming");
    // At least the one reconnection after the restart (a loaded machine may add a spurious stall).
    EXPECT_GE(right["reconnects"].get<int>(), 1) << right.dump();
    EXPECT_EQ(right["connects"].get<int>(), right["reconnects"].get<int>() + 1) << right.dump();
    EXPECT_GT(right["last_outage_s"].get<double>(), 0.0);
    EXPECT_GE(stats["sets"]["incomplete"].get<int>(), 5);
    std::cout << "[ timing   ] right MISSING (with 5 good two-camera frames) " << missing_after_s
              << " s after the kill; all three OK again " << back_after_s << " s after the restart\n";
    std::cout << "[ stats    ] " << stats.dump() << "\n";
}

}  // namespace
