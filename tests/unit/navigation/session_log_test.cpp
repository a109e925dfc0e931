#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "nav_fixture.hpp"
#include "trident/navigation/session_log.hpp"

using namespace trident;
using namespace trident::navigation;
using namespace trident::navigation::test;

namespace {

std::filesystem::path tempLog(const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() / ("trident_nav_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    return dir / name;
}

// Writes `n` frames of a wandering drill, some of them degraded, missing or stale.
void writeSession(const std::filesystem::path& path, int n) {
    NavigatorOptions o;
    o.nerve_canal_mm = {{14, 10, 36}, {14, 30, 36}};
    o.nerve_canal_radius_mm = 1.0;
    o.implant_radius_mm = 2.0;
    Navigator nav(drill(), registration(), plan(), o);
    SessionLogWriter log(path, nav);
    std::mt19937 rng(3);
    std::normal_distribution<double> n01(0.0, 1.0);
    for (int i = 0; i < n; ++i) {
        auto frame = frameWithTip({0.3 * n01(rng), 0.3 * n01(rng), 0.1 * i}, {0.05 * n01(rng), 0.05 * n01(rng), 1.0});
        frame.timestamp.frame_index = static_cast<std::uint64_t>(i);
        frame.timestamp.time += std::chrono::milliseconds(33 * i);
        if (i % 7 == 3) frame.tools[0].status = ToolStatus::DEGRADED, frame.cameras["left"] = CameraStatus::BLOCKED;
        if (i % 11 == 5) frame.tools[1].pose.reset(), frame.tools[1].status = ToolStatus::MISSING;
        const double age = i % 13 == 6 ? 150.0 : 12.5;
        const auto now = frame.timestamp.time + std::chrono::duration_cast<SteadyClock::duration>(
                                                    std::chrono::duration<double, std::milli>(age));
        log.writeFrame(frame, nav.update(frame, now), age);
    }
}

}  // namespace

TEST(SessionLog, ReplayReproducesTheGuidanceExactly) {
    const auto path = tempLog("replay.jsonl");
    writeSession(path, 120);
    const auto log = readSessionLog(path);
    ASSERT_EQ(log.frames.size(), 120u);
    int invalid = 0;
    for (const auto& f : log.frames) invalid += f.navigation["state"] == "INVALID";
    EXPECT_GT(invalid, 10);  // the session holds missing and stale frames, not only good ones
    const auto r = replay(log);
    EXPECT_EQ(r.frames, 120);
    EXPECT_EQ(r.mismatches, 0) << (r.first_differences.empty() ? "" : r.first_differences[0]);
    EXPECT_EQ(r.max_abs_difference, 0.0);
}

TEST(SessionLog, ReplayDetectsATamperedValue) {
    const auto path = tempLog("tampered.jsonl");
    writeSession(path, 10);
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    auto j = nlohmann::json::parse(lines[4]);
    j["guidance"]["lateral_mm"] = j["guidance"]["lateral_mm"].get<double>() + 1e-6;
    lines[4] = j.dump();
    std::ofstream out(path);
    for (const auto& l : lines) out << l << "\n";
    out.close();
    const auto r = replay(readSessionLog(path));
    EXPECT_EQ(r.mismatches, 1);
    EXPECT_NEAR(r.max_abs_difference, 1e-6, 1e-9);
}

TEST(SessionLog, ACrashLosesAtMostTheFrameInFlight) {
    const auto path = tempLog("crash.jsonl");
    writeSession(path, 20);
    const auto size = std::filesystem::file_size(path);
    std::filesystem::resize_file(path, size - 40);  // the last line cut mid-write
    const auto log = readSessionLog(path);
    EXPECT_EQ(log.frames.size(), 19u);
    EXPECT_EQ(log.truncated_lines, 1);
    EXPECT_EQ(replay(log).mismatches, 0);
}

TEST(SessionLog, AMalformedLineNamesFileAndLine) {
    const auto path = tempLog("bad.jsonl");
    writeSession(path, 5);
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    lines[2] = "{not json";
    std::ofstream out(path);
    for (const auto& l : lines) out << l << "\n";
    out.close();
    try {
        readSessionLog(path);
        FAIL() << "expected an error";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("bad.jsonl:3"), std::string::npos) << e.what();
    }
}
