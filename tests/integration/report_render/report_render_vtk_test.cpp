// The report's figures rendered by VTK on a private Xvfb: PNGs that decode to the expected size, carry
// real content where it belongs, are written beside the report and embedded in the page.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../../unit/test_files.hpp"
#include "trident/report_render/report_render.hpp"
#include "trident/virtual_display/virtual_display.hpp"

namespace dv = trident::deviation;
namespace rr = trident::report_render;
namespace fs = std::filesystem;

namespace {

using trident::test::readFile;

struct Rgb {
    int r, g, b;
};

struct Image {
    int width = 0, height = 0;
    std::vector<unsigned char> rgb;  // rows top to bottom
    Rgb at(int x, int y) const {
        const auto* p = &rgb[3 * (static_cast<std::size_t>(y) * width + x)];
        return {p[0], p[1], p[2]};
    }
};

Image decode(const std::string& png) {
    vtkNew<vtkPNGReader> reader;
    reader->SetMemoryBuffer(png.data());
    reader->SetMemoryBufferLength(static_cast<vtkIdType>(png.size()));
    reader->Update();
    vtkImageData* img = reader->GetOutput();
    Image out;
    int dims[3];
    img->GetDimensions(dims);
    out.width = dims[0];
    out.height = dims[1];
    const int c = img->GetNumberOfScalarComponents();
    out.rgb.resize(3 * static_cast<std::size_t>(out.width) * out.height);
    for (int y = 0; y < out.height; ++y) {
        for (int x = 0; x < out.width; ++x) {
            const auto* p = static_cast<unsigned char*>(img->GetScalarPointer(x, out.height - 1 - y, 0));
            for (int k = 0; k < 3; ++k) out.rgb[3 * (static_cast<std::size_t>(y) * out.width + x) + k] = p[c >= 3 ? k : 0];
        }
    }
    return out;
}

double greyStd(const Image& img) {
    double s = 0, s2 = 0;
    const double n = static_cast<double>(img.width) * img.height;
    for (std::size_t i = 0; i < img.rgb.size(); i += 3) {
        const double v = (img.rgb[i] + img.rgb[i + 1] + img.rgb[i + 2]) / 3.0;
        s += v;
        s2 += v * v;
    }
    return std::sqrt(std::max(0.0, s2 / n - (s / n) * (s / n)));
}

bool near(Rgb a, Rgb b, int tol = 30) {
    return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

// Pixels of colour `c` in columns [x0, x1).
int countColour(const Image& img, Rgb c, int x0, int x1) {
    int n = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = x0; x < x1; ++x) n += near(img.at(x, y), c) ? 1 : 0;
    return n;
}

// The tallest run of colour `c` in column x.
int columnHeight(const Image& img, Rgb c, int x) {
    int n = 0;
    for (int y = 0; y < img.height; ++y) n += near(img.at(x, y), c, 20) ? 1 : 0;
    return n;
}

// Trial "big" has a 2.4 mm entry deviation, the others 0.2 and 0.4 mm; points on trial "p".
std::vector<dv::TrialRecord> trials() {
    std::vector<dv::TrialRecord> t = {
        dv::makeTrialRecord("small", {0, 0, 0}, {0, 0, -10}, {0.2, 0, 0}, {0.3, 0, -10.2}),
        dv::makeTrialRecord("big", {8, 0, 0}, {8, 0, -10}, {8, 2.4, 0}, {8.5, 1.0, -10.5}),
        dv::makeTrialRecord("p", {16, 0, 0}, {16, 0, -10}, {16.4, 0, 0}, {16.2, 0.3, -9.6})};
    t[0].implant_diameter_mm = 4.1;
    t[1].implant_diameter_mm = 3.5;
    for (int i = 0; i <= 10; ++i) t[2].points.push_back({16.4 - 0.02 * i, 0.03 * i, -0.96 * i});
    return t;
}

// Mesa unloads its DRI driver when the last X connection closes, and LSan then cannot name the module of
// the driver's leaks at exit (lsan.supp could not match them). Keeping the driver loaded lets it.
void keepMesaDriverLoaded() {
    static void* const driver = ::dlopen("/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so", RTLD_NOW | RTLD_NODELETE);
    (void)driver;
}

class VtkFigures : public ::testing::Test {
protected:
    void SetUp() override {
        keepMesaDriverLoaded();
        if (!rr::builtWithVtk()) GTEST_SKIP() << "built without VTK";
        if (!trident::virtual_display::findProgram("Xvfb"))
            GTEST_SKIP() << "Xvfb is not installed (the xvfb package, scripts/bootstrap.sh)";
        ::unsetenv("DISPLAY");  // as on CI: the renderer starts its own Xvfb
    }
};

}  // namespace

TEST_F(VtkFigures, RendersThreeFiguresWithContent) {
    const auto plots = rr::renderPlots(trials(), {rr::PlotMode::Vtk, false, "Xvfb"});
    ASSERT_EQ(plots.renderer, "vtk");
    EXPECT_TRUE(plots.reason.find("private Xvfb (no usable DISPLAY)") != std::string::npos) << plots.reason;
    ASSERT_EQ(plots.figures.size(), 3u);
    fs::create_directories(TRIDENT_FIGURE_DIR);
    const rr::FigureSpec specs[] = {rr::kBarsFigure, rr::kSnapshotFigure, rr::kTargetFigure};
    std::vector<Image> images;
    for (std::size_t i = 0; i < 3; ++i) {
        const auto& f = plots.figures[i];
        EXPECT_EQ(f.file, specs[i].file);
        EXPECT_FALSE(f.caption.empty());
        ASSERT_GT(f.png.size(), 8u);
        EXPECT_EQ(f.png.substr(1, 3), "PNG");
        std::ofstream(fs::path(TRIDENT_FIGURE_DIR) / f.file, std::ios::binary) << f.png;
        images.push_back(decode(f.png));
        EXPECT_EQ(images.back().width, specs[i].width) << f.file;
        EXPECT_EQ(images.back().height, specs[i].height) << f.file;
        EXPECT_GT(greyStd(images.back()), 15.0) << f.file << " looks blank";
    }

    // Bars: each panel holds bars of its colour; in the entry panel the tallest bar is the middle trial's.
    const Image& bars = images[0];
    const int third = bars.width / 3;
    const Rgb entry{77, 120, 168}, exit{245, 133, 23}, angle{84, 163, 74};
    EXPECT_GT(countColour(bars, entry, 0, third), 2000);
    EXPECT_LT(countColour(bars, entry, third, bars.width), 200);
    EXPECT_GT(countColour(bars, exit, third, 2 * third), 2000);
    EXPECT_GT(countColour(bars, angle, 2 * third, bars.width), 2000);
    int tallest_x = 0, tallest = 0;
    for (int x = 0; x < third; ++x) {
        const int h = columnHeight(bars, entry, x);
        if (h > tallest) tallest = h, tallest_x = x;
    }
    EXPECT_GT(tallest_x, third / 3) << "the 2.4 mm bar is the middle one of three";
    EXPECT_LT(tallest_x, 2 * third * 5 / 6);
    EXPECT_GT(tallest, bars.height / 3) << "a bar near the top of its axis";

    // Snapshot: planned (red) and actual (blue) in each of the three views.
    const Image& snap = images[1];
    const Rgb red{214, 38, 41}, blue{31, 94, 191};
    const int cuts[] = {0, snap.width * 4 / 10, snap.width * 7 / 10, snap.width};
    for (int v = 0; v < 3; ++v) {
        EXPECT_GT(countColour(snap, red, cuts[v], cuts[v + 1]), 20) << "view " << v;
        EXPECT_GT(countColour(snap, blue, cuts[v], cuts[v + 1]), 20) << "view " << v;
    }
    // Target: entry (red) and apex (blue) markers.
    EXPECT_GT(countColour(images[2], red, 0, images[2].width), 50);
    EXPECT_GT(countColour(images[2], blue, 0, images[2].width), 50);
}

TEST_F(VtkFigures, ReportEmbedsTheFigures) {
    const auto plots = rr::renderPlots(trials());
    ASSERT_EQ(plots.renderer, "vtk") << plots.reason;
    const auto out = fs::temp_directory_path() / ("trident_rr_vtk_" + std::to_string(::getpid()));
    fs::remove_all(out);
    dv::writeReport(trials(), out, {}, {}, plots);
    const auto html = readFile(out / "report.html");
    for (const auto& f : plots.figures) {
        ASSERT_TRUE(fs::exists(out / f.file)) << f.file;
        EXPECT_EQ(readFile(out / f.file), f.png);
        EXPECT_NE(html.find("src=\"data:image/png;base64," + dv::base64(f.png) + "\""), std::string::npos) << f.file;
    }
    EXPECT_EQ(html.find("<svg"), std::string::npos);
    EXPECT_EQ(html.find("http"), std::string::npos);
    EXPECT_NE(html.find("Plots: VTK, rendered off-screen to PNG (renderer &quot;vtk&quot;"), std::string::npos);
    const auto j = nlohmann::json::parse(readFile(out / "report.json"));
    EXPECT_EQ(j["plots"]["renderer"], "vtk");
    EXPECT_EQ(j["plots"]["files"].size(), 3u);
    fs::remove_all(out);
}
