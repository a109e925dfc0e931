// Choosing the plot renderer without an X server: svg on request, the SVG fallback (and why) when VTK
// cannot render, an error when vtk is insisted on.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../test_files.hpp"
#include "trident/report_render/report_render.hpp"

namespace dv = trident::deviation;
namespace rr = trident::report_render;
namespace fs = std::filesystem;

namespace {

// This process's folder, removed at exit.
const fs::path& dir() {
    static const trident::test::TempDir d;
    return d.path();
}

using trident::test::readFile;

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::vector<dv::TrialRecord> trials() {
    return {dv::makeTrialRecord("a", {0, 0, 0}, {0, 0, -10}, {0.4, 0, 0}, {0.4, 0, -10}),
            dv::makeTrialRecord("b", {5, 0, 0}, {5, 0, -10}, {5, 0.9, 0}, {5.5, 0, -10})};
}

// No DISPLAY for this process, so a renderer has to start its own server.
class NoDisplay : public ::testing::Test {
protected:
    void SetUp() override { ::unsetenv("DISPLAY"); }
};

}  // namespace

TEST(PlotMode, ParsesTheThreeModes) {
    EXPECT_EQ(rr::parsePlotMode("auto", "x"), rr::PlotMode::Auto);
    EXPECT_EQ(rr::parsePlotMode("vtk", "x"), rr::PlotMode::Vtk);
    EXPECT_EQ(rr::parsePlotMode("svg", "x"), rr::PlotMode::Svg);
    EXPECT_STREQ(rr::plotModeName(rr::PlotMode::Vtk), "vtk");
    try {
        rr::parsePlotMode("png", "site.json: /plots");
        ADD_FAILURE() << "png accepted";
    } catch (const trident::ConfigError& e) {
        EXPECT_TRUE(contains(e.what(), "site.json: /plots: expected \"auto\", \"vtk\" or \"svg\", got \"png\""))
            << e.what();
    }
}

TEST_F(NoDisplay, SvgOnRequest) {
    rr::RenderOptions o;
    o.mode = rr::PlotMode::Svg;
    const auto plots = rr::renderPlots(trials(), o);
    EXPECT_EQ(plots.renderer, "svg");
    EXPECT_TRUE(plots.figures.empty());
    EXPECT_EQ(plots.reason, "SVG plots requested (plots = svg)");
}

TEST_F(NoDisplay, FallsBackToSvgWithoutXvfbAndSaysWhy) {
    rr::RenderOptions o;
    o.xvfb_program = "trident-no-such-Xvfb";
    const auto plots = rr::renderPlots(trials(), o);
    EXPECT_EQ(plots.renderer, "svg");
    EXPECT_TRUE(plots.figures.empty());
    EXPECT_TRUE(contains(plots.reason, "fallback to SVG: VTK rendering unavailable")) << plots.reason;
    if (rr::builtWithVtk()) {
        EXPECT_TRUE(contains(plots.reason, "not found on PATH")) << plots.reason;
    }

    const auto out = dir() / "fallback";
    dv::writeReport(trials(), out, {}, {}, plots);
    const auto html = readFile(out / "report.html");
    EXPECT_TRUE(contains(html, "Plots: built-in SVG (renderer &quot;svg&quot;; fallback to SVG")) << "stated";
    std::size_t svgs = 0;
    for (auto p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1)) ++svgs;
    EXPECT_EQ(svgs, 3u);
    const auto j = nlohmann::json::parse(readFile(out / "report.json"));
    EXPECT_EQ(j["plots"]["renderer"], "svg");
    EXPECT_EQ(j["plots"]["reason"], plots.reason);
    EXPECT_FALSE(fs::exists(out / rr::kBarsFigure.file));
}

TEST_F(NoDisplay, FallsBackToSvgWhenTheServerFails) {
    // A stand-in Xvfb that reports a display nobody serves: rendering is forced to fail.
    const auto fake = dir() / "liar";
    std::ofstream(fake) << "#!/bin/sh\necho 9876 >&$2\nexec sleep 60\n";
    fs::permissions(fake, fs::perms::owner_all);
    rr::RenderOptions o;
    o.xvfb_program = fake.string();
    o.force_xvfb = true;
    const auto plots = rr::renderPlots(trials(), o);
    EXPECT_EQ(plots.renderer, "svg");
    if (rr::builtWithVtk()) {
        EXPECT_TRUE(contains(plots.reason, "does not accept connections")) << plots.reason;
    }

    o.mode = rr::PlotMode::Vtk;  // insisting on VTK: an error naming the cause, no fallback
    try {
        rr::renderPlots(trials(), o);
        ADD_FAILURE() << "no error";
    } catch (const rr::RenderError& e) {
        EXPECT_TRUE(contains(e.what(), "VTK plots (plots = vtk) failed")) << e.what();
    }
}

TEST(ReportRender, VtkFiguresNeedADisplayThatAnswers) {
    if (!rr::builtWithVtk()) GTEST_SKIP() << "built without VTK";
    EXPECT_THROW(rr::renderVtkFigures(trials(), ":9876"), rr::RenderError);
    EXPECT_THROW(rr::renderVtkFigures({}, ":9876"), rr::RenderError);
}
