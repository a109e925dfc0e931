// VirtualDisplay's refusals, without an X server: Xvfb missing, exiting early, silent, or lying.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "trident/virtual_display/virtual_display.hpp"

namespace vd = trident::virtual_display;
namespace fs = std::filesystem;

namespace {

fs::path dir() {
    static const fs::path d = [] {
        auto p = fs::temp_directory_path() / ("trident_vd_unit_" + std::to_string(::getpid()));
        fs::remove_all(p);
        fs::create_directories(p);
        return p;
    }();
    return d;
}

// An executable shell script standing in for Xvfb ($2 is the -displayfd descriptor).
std::string fakeXvfb(const std::string& name, const std::string& body) {
    const auto p = dir() / name;
    std::ofstream(p) << "#!/bin/sh\n" << body << "\n";
    fs::permissions(p, fs::perms::owner_all);
    return p.string();
}

std::string errorOf(const vd::VirtualDisplayOptions& o) {
    try {
        vd::VirtualDisplay d(o);
        return "";
    } catch (const vd::VirtualDisplayError& e) {
        return e.what();
    }
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(VirtualDisplay, FindsProgramsOnPath) {
    EXPECT_TRUE(vd::findProgram("sh").has_value());
    EXPECT_FALSE(vd::findProgram("trident-no-such-program").has_value());
    EXPECT_FALSE(vd::findProgram("/nonexistent/Xvfb").has_value());
    EXPECT_FALSE(vd::findProgram("").has_value());
}

TEST(VirtualDisplay, ClearErrorWhenXvfbIsNotOnPath) {
    vd::VirtualDisplayOptions o;
    o.program = "trident-no-such-Xvfb";
    o.force = true;
    const auto e = errorOf(o);
    EXPECT_TRUE(contains(e, "trident-no-such-Xvfb is not found on PATH")) << e;
    EXPECT_TRUE(contains(e, "xvfb package")) << e;

    // The real name with a PATH that lacks it, and no DISPLAY: the same refusal.
    const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
    const char* display = std::getenv("DISPLAY");
    const std::string saved_display = display ? display : "";
    ::setenv("PATH", dir().c_str(), 1);
    ::unsetenv("DISPLAY");
    const auto e2 = errorOf({});
    ::setenv("PATH", path.c_str(), 1);
    if (display) ::setenv("DISPLAY", saved_display.c_str(), 1);
    EXPECT_TRUE(contains(e2, "Xvfb is not found on PATH")) << e2;
    EXPECT_TRUE(contains(e2, "DISPLAY unset")) << e2;
}

TEST(VirtualDisplay, UnusableDisplayNames) {
    EXPECT_FALSE(vd::displayUsable(":9876"));
    EXPECT_FALSE(vd::displayHasGlx(":9876"));
}

TEST(VirtualDisplay, ReportsAnXvfbThatExitsEarlyWithItsOutput) {
    vd::VirtualDisplayOptions o;
    o.program = fakeXvfb("exits", "echo 'cannot open the screen' >&2\nexit 3");
    o.force = true;
    const auto e = errorOf(o);
    EXPECT_TRUE(contains(e, "exited with status 3 before reporting a display")) << e;
    EXPECT_TRUE(contains(e, "cannot open the screen")) << e;
}

TEST(VirtualDisplay, GivesUpOnASilentXvfbAndStopsIt) {
    vd::VirtualDisplayOptions o;
    o.program = fakeXvfb("silent", "echo $$ > " + (dir() / "silent.pid").string() + "\nexec sleep 60");
    o.force = true;
    o.timeout = std::chrono::milliseconds(300);
    const auto e = errorOf(o);
    EXPECT_TRUE(contains(e, "did not report a display within 300 ms")) << e;
    pid_t pid = 0;
    std::ifstream(dir() / "silent.pid") >> pid;
    ASSERT_GT(pid, 0);
    EXPECT_EQ(::kill(pid, 0), -1) << "the fake server was left running";
}

TEST(VirtualDisplay, RefusesADisplayThatDoesNotAnswer) {
    vd::VirtualDisplayOptions o;
    o.program = fakeXvfb("liar", "echo 9876 >&$2\nexec sleep 60");
    o.force = true;
    const auto e = errorOf(o);
    EXPECT_TRUE(contains(e, "reported display :9876, but it does not accept connections")) << e;
}
