// VirtualDisplay with the real Xvfb: started, answering, reused through DISPLAY, stopped and reaped.
#include <gtest/gtest.h>
#include <signal.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "trident/virtual_display/virtual_display.hpp"

namespace vd = trident::virtual_display;

namespace {

bool haveXvfb() { return vd::findProgram("Xvfb").has_value(); }

}  // namespace

TEST(VirtualDisplayXvfb, StartsAndStopsAPrivateXvfb) {
    if (!haveXvfb()) GTEST_SKIP() << "Xvfb is not installed (the xvfb package, scripts/bootstrap.sh)";
    pid_t pid = -1;
    std::string name;
    {
        vd::VirtualDisplayOptions o;
        o.force = true;
        const vd::VirtualDisplay display(o);
        ASSERT_TRUE(display.started());
        pid = display.pid();
        name = display.name();
        ASSERT_GT(pid, 0);
        EXPECT_EQ(name.rfind(':', 0), 0u) << name;
        EXPECT_TRUE(vd::displayUsable(name));
        EXPECT_TRUE(vd::displayHasGlx(name));
        EXPECT_NE(display.describe().find("private Xvfb " + name), std::string::npos) << display.describe();
        EXPECT_EQ(::kill(pid, 0), 0);
    }
    // Stopped and reaped: no such process (not even a zombie), the display gone, its lock file removed.
    errno = 0;
    EXPECT_EQ(::kill(pid, 0), -1);
    EXPECT_EQ(errno, ESRCH);
    // Another test's Xvfb may take the freed display number at once: then the display answers again and the
    // lock file names that server, never the one stopped here.
    const std::string lock = "/tmp/.X" + name.substr(1) + "-lock";
    if (std::ifstream in(lock); in) {
        long lock_pid = 0;
        in >> lock_pid;
        EXPECT_NE(lock_pid, static_cast<long>(pid)) << lock << " still names the stopped server";
    } else {
        EXPECT_FALSE(vd::displayUsable(name));
    }
}

TEST(VirtualDisplayXvfb, UsesDisplayWhenItAnswersAndStartsOneOtherwise) {
    if (!haveXvfb()) GTEST_SKIP() << "Xvfb is not installed (the xvfb package, scripts/bootstrap.sh)";
    const char* saved = std::getenv("DISPLAY");
    const std::string saved_value = saved ? saved : "";
    vd::VirtualDisplayOptions forced;
    forced.force = true;
    const vd::VirtualDisplay server(forced);
    ::setenv("DISPLAY", server.name().c_str(), 1);
    {
        const vd::VirtualDisplay reused;
        EXPECT_FALSE(reused.started());
        EXPECT_EQ(reused.pid(), -1);
        EXPECT_EQ(reused.name(), server.name());
        EXPECT_EQ(reused.describe(), "DISPLAY " + server.name());
    }
    ::setenv("DISPLAY", ":9876", 1);  // nothing there: a private one is started
    {
        const vd::VirtualDisplay own;
        EXPECT_TRUE(own.started());
        EXPECT_NE(own.name(), server.name());
        EXPECT_TRUE(vd::displayUsable(own.name()));
    }
    if (saved) ::setenv("DISPLAY", saved_value.c_str(), 1);
    else ::unsetenv("DISPLAY");
    EXPECT_TRUE(vd::displayUsable(server.name())) << "the first server is untouched";
}
