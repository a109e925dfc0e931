// Staleness and rates use the monotonic clock: `trident run` with the system clock jumping an hour forward
// and two hours back (an LD_PRELOAD shim, tests/fixtures/clock_jump) shows what it shows without the jumps:
// every tool live, the nominal frame rate, no tracker problem.
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"

using nlohmann::json;

namespace {

const std::string kSite = std::string(TRIDENT_SOURCE_DIR) + "/resources/sites/simulator.json";

// `command` with the shim preloaded and the wall clock jumping as `jumps` says (CLOCK_JUMPS).
std::string withJumps(const std::string& jumps, const std::string& command) {
    // Under ASan the shim comes before the sanitizer runtime in the library list; that is intended here.
    return "env CLOCK_JUMPS=" + jumps + " LD_PRELOAD=" + TRIDENT_CLOCK_JUMP_SHIM +
           " ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0 " + command;
}

std::vector<json> statusLines(const std::string& out) {
    std::vector<json> lines;
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);) {
        if (!line.empty() && line.front() == '{') lines.push_back(json::parse(line));
    }
    return lines;
}

long runSeconds(const std::string& command) {
    const auto r = trident::test::runCommand(command);
    return r.code == 0 ? std::stol(r.out) : -1;
}

}  // namespace

TEST(ClockJump, TheShimMovesTheWallClockOfTheProcess) {
    const long now = std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count();
    const long shifted = runSeconds(withJumps("0:3600", "date +%s"));
    EXPECT_NEAR(static_cast<double>(shifted - now), 3600.0, 5.0);
}

TEST(ClockJump, AJumpOfTheSystemClockChangesNothingShown) {
    // 1 h forward after 1.5 s, 2 h back after 3 s.
    const auto r = trident::test::runCommand(
        withJumps("1.5:3600,3:-7200", std::string(TRIDENT_BIN) + " run " + kSite + " --headless --json --duration 5"));
    ASSERT_EQ(r.code, 0) << r.out;
    const auto lines = statusLines(r.out);
    ASSERT_GE(lines.size(), 4u) << r.out;
    for (std::size_t i = 1; i < lines.size(); ++i) {  // the first second holds the start
        const auto& s = lines[i];
        EXPECT_FALSE(s.contains("tracker_error")) << s.dump();
        // The simulator's nominal 60 Hz, measured over the monotonic second (a wall-clock rate would be
        // near 0 after the forward jump and negative after the backward one).
        EXPECT_GT(s.at("frame_rate_hz").get<double>(), 30.0) << s.dump();
        EXPECT_LT(s.at("frame_rate_hz").get<double>(), 90.0) << s.dump();
        ASSERT_EQ(s.at("tools").size(), 2u) << s.dump();
        for (const auto& t : s.at("tools")) EXPECT_EQ(t.at("status"), "OK") << s.dump();
    }
}
