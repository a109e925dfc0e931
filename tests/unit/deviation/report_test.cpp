// Report files: they exist and parse (JSON, CSV), and the HTML is self-contained.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../test_files.hpp"
#include "trident/deviation/plot_axes.hpp"
#include "trident/deviation/report.hpp"
#include "trident/sdk/errors.hpp"

namespace dv = trident::deviation;
namespace fs = std::filesystem;
using Eigen::Vector3d;

namespace {

using trident::test::readFile;

fs::path freshDir(const std::string& name) {
    const auto d = fs::temp_directory_path() / ("trident_deviation_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    return d;
}

std::vector<std::string> splitCsvLine(const std::string& line) {
    std::vector<std::string> out;
    std::string cur;
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quoted) {
            if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
                cur += '"';
                ++i;
            } else if (c == '"') {
                quoted = false;
            } else {
                cur += c;
            }
        } else if (c == '"') {
            quoted = true;
        } else if (c == ',') {
            out.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    out.push_back(cur);
    return out;
}

// Three trials at site 46 with known offsets: a shift, a tilt and a deeper hole.
std::vector<dv::TrialRecord> trials() {
    const Vector3d e(10, 20, 30), a(10, 20, 20);
    std::vector<dv::TrialRecord> t;
    t.push_back(dv::makeTrialRecord("shift, 0.5 mm", e, a, e + Vector3d(0.3, 0.4, 0), a + Vector3d(0.3, 0.4, 0)));
    t.push_back(dv::makeTrialRecord("tilt <2 deg> & \"q\"", e, a, e,
                                    e + 10 * (Eigen::AngleAxisd(2 * 3.14159265358979 / 180, Vector3d::UnitX()) *
                                              Vector3d(0, 0, -1))));
    auto deeper = dv::makeTrialRecord("deeper", e, a, e, a + Vector3d(0, 0, -1.0));
    deeper.points = {e, (e + a) / 2, a + Vector3d(0, 0, -1.0)};
    deeper.fit = dv::fitLine(deeper.points);
    t.push_back(deeper);
    return t;
}

}  // namespace

TEST(Report, WritesJsonCsvAndHtmlThatParse) {
    const auto dir = freshDir("files");
    const auto t = trials();
    const nlohmann::json params{{"seed", 42}, {"tremor", {{"enabled", false}}}};
    dv::writeReport(t, dir / "nested", params);
    ASSERT_TRUE(fs::exists(dir / "nested" / "report.json"));
    ASSERT_TRUE(fs::exists(dir / "nested" / "report.csv"));
    ASSERT_TRUE(fs::exists(dir / "nested" / "report.html"));

    const auto j = nlohmann::json::parse(readFile(dir / "nested" / "report.json"));
    ASSERT_EQ(j.at("trials").size(), 3u);
    EXPECT_NEAR(j["trials"][0]["entry_mm"].get<double>(), 0.5, 1e-12);
    EXPECT_NEAR(j["trials"][0]["exit_mm"].get<double>(), 0.5, 1e-12);
    EXPECT_NEAR(j["trials"][1]["angle_deg"].get<double>(), 2.0, 1e-9);
    EXPECT_NEAR(j["trials"][2]["depth_mm"].get<double>(), 1.0, 1e-12);
    EXPECT_EQ(j["trials"][2]["fit"]["points"].get<int>(), 3);
    EXPECT_FALSE(j["trials"][0].contains("fit"));
    EXPECT_EQ(j["summary"]["entry"]["n"].get<int>(), 3);
    EXPECT_NEAR(j["summary"]["entry"]["mean"].get<double>(), 0.5 / 3, 1e-12);
    EXPECT_NEAR(j["summary"]["exit"]["max"].get<double>(), 1.0, 1e-12);
    EXPECT_EQ(j["parameters"], params);
    ASSERT_FALSE(j["reference"].empty());
    EXPECT_NEAR(j["reference"][0]["entry_mean"].get<double>(), 0.553, 1e-12);
    EXPECT_TRUE(j["reference"][1]["entry_std"].is_null());  // not published

    std::istringstream csv(readFile(dir / "nested" / "report.csv"));
    std::vector<std::vector<std::string>> rows;
    for (std::string line; std::getline(csv, line);) rows.push_back(splitCsvLine(line));
    ASSERT_EQ(rows.size(), 1u + 3u + 5u);  // header, trials, mean / std / population_std / max / n
    for (const auto& r : rows) EXPECT_EQ(r.size(), 8u);
    EXPECT_EQ(rows[0][0], "row");
    EXPECT_EQ(rows[1][1], "shift, 0.5 mm");
    EXPECT_EQ(rows[2][1], "tilt <2 deg> & \"q\"");
    EXPECT_NEAR(std::stod(rows[2][4]), 2.0, 1e-6);
    EXPECT_EQ(rows[4][0], "mean");
    EXPECT_NEAR(std::stod(rows[4][2]), 0.5 / 3, 1e-6);
    EXPECT_EQ(rows[8][0], "n");
    EXPECT_EQ(rows[8][2], "3");
}

TEST(Report, HtmlIsSelfContainedAndEscaped) {
    const auto html = dv::reportHtml(trials(), {{"note", "a <b> tag"}}).str();
    for (const char* banned : {"http", "src=", "href", "url(", "<script", "@import", "<link", "<img"})
        EXPECT_EQ(html.find(banned), std::string::npos) << banned;
    std::size_t svgs = 0;
    for (auto p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1)) ++svgs;
    EXPECT_EQ(svgs, 3u);
    EXPECT_NE(html.find("tilt &lt;2 deg&gt; &amp; &quot;q&quot;"), std::string::npos);
    EXPECT_EQ(html.find("<2 deg>"), std::string::npos);
    EXPECT_NE(html.find("Table 1"), std::string::npos);
    EXPECT_NE(html.find("Bi et al. 2022"), std::string::npos);
    EXPECT_NE(html.find("Std (n, as paper Table 1)"), std::string::npos);
    EXPECT_NE(html.find("/note"), std::string::npos);  // parameters echoed
    EXPECT_EQ(html.find("a <b> tag"), std::string::npos);
}

TEST(Report, HtmlReportIsComposable) {
    const auto dir = freshDir("compose");
    dv::writeReport(trials(), dir, {}, [](dv::HtmlReport& h) {
        h.addHeading("Error budget");
        h.addTable("Table 2 speed", {"stage", "ms"}, {{"detect", "1.5"}});
        h.addParagraph("x < y");
    });
    const auto html = readFile(dir / "report.html");
    EXPECT_NE(html.find("<h2>Error budget</h2>"), std::string::npos);
    EXPECT_NE(html.find("<td>detect</td><td>1.5</td>"), std::string::npos);
    EXPECT_NE(html.find("<p>x &lt; y</p>"), std::string::npos);
    EXPECT_LT(html.find("Table 1 layout"), html.find("Error budget"));
}

TEST(Report, SvgPlotsAreWellFormedFragments) {
    const auto t = trials();
    for (const auto& svg : {dv::deviationBarChartSvg(t), dv::planVsActualSvg(t), dv::lateralTargetSvg(t)}) {
        EXPECT_EQ(svg.rfind("<svg", 0), 0u);
        EXPECT_EQ(svg.substr(svg.size() - 6), "</svg>");
        EXPECT_EQ(svg.find("nan"), std::string::npos);
        EXPECT_EQ(svg.find("inf"), std::string::npos);
    }
    EXPECT_NE(dv::planVsActualSvg(t).find(" mm</text>"), std::string::npos);  // scale bar
    // One trial, and a trial whose actual axis equals its plan, still draw.
    const auto same = dv::makeTrialRecord("same", Vector3d(0, 0, 0), Vector3d(0, 0, -10), Vector3d(0, 0, 0),
                                          Vector3d(0, 0, -10));
    for (const auto& svg : {dv::deviationBarChartSvg({same}), dv::planVsActualSvg({same}), dv::lateralTargetSvg({same})})
        EXPECT_EQ(svg.find("nan"), std::string::npos);
}

TEST(Report, RefusesAnEmptySeriesAndAnUnwritableFolder) {
    const auto dir = freshDir("refuse");
    EXPECT_THROW(dv::writeReport({}, dir), trident::ConfigError);
    fs::create_directories(dir);
    std::ofstream(dir / "a_file") << "x";
    EXPECT_THROW(dv::writeReport(trials(), dir / "a_file"), trident::Error);
}

TEST(Report, Base64AndEmbeddedPng) {
    EXPECT_EQ(dv::base64(""), "");
    EXPECT_EQ(dv::base64("f"), "Zg==");
    EXPECT_EQ(dv::base64("fo"), "Zm8=");
    EXPECT_EQ(dv::base64("foo"), "Zm9v");
    EXPECT_EQ(dv::base64("foobar"), "Zm9vYmFy");
    EXPECT_EQ(dv::base64(std::string("\xff\x00\xfe", 3)), "/wD+");
    dv::HtmlReport h("t");
    h.addPng("a <plot>", "PNGDATA", "alt \"x\"");
    const auto html = h.str();
    EXPECT_NE(html.find("<img alt=\"alt &quot;x&quot;\" src=\"data:image/png;base64,UE5HREFUQQ==\">"),
              std::string::npos)
        << html;
    EXPECT_NE(html.find("<figcaption>a &lt;plot&gt;</figcaption>"), std::string::npos);
}

TEST(Report, PlotsAreStatedAndPngFiguresReplaceTheSvg) {
    const auto svg = dv::reportJson(trials());
    EXPECT_EQ(svg["plots"]["renderer"], "svg");
    EXPECT_EQ(svg["plots"]["reason"], "built-in SVG plots");
    dv::ReportPlots plots;
    plots.renderer = "vtk";
    plots.reason = "test renderer";
    plots.figures = {{"one.png", "first", "PNG1"}, {"two.png", "second", "PNG2"}};
    const auto dir = freshDir("png");
    dv::writeReport(trials(), dir, {}, {}, plots);
    EXPECT_EQ(readFile(dir / "one.png"), "PNG1");
    EXPECT_EQ(readFile(dir / "two.png"), "PNG2");
    const auto html = readFile(dir / "report.html");
    EXPECT_EQ(html.find("<svg"), std::string::npos);
    EXPECT_NE(html.find("renderer &quot;vtk&quot;; test renderer"), std::string::npos);
    EXPECT_NE(html.find("base64," + dv::base64("PNG2")), std::string::npos);
    const auto j = nlohmann::json::parse(readFile(dir / "report.json"));
    EXPECT_EQ(j["plots"]["files"], nlohmann::json::array({"one.png", "two.png"}));
    plots.figures = {{"../escape.png", "bad", "X"}};
    EXPECT_THROW(dv::writeReport(trials(), dir, {}, {}, plots), trident::Error);
}

TEST(SiteLabels, TrialsAtOneSiteShareOneLabel) {
    const Vector3d e(10, 20, 30), a(10, 20, 40), far(25, 20, 30);
    std::vector<dv::TrialRecord> t;
    for (int i = 1; i <= 5; ++i)  // five trials at one site, within 1 mm of each other
        t.push_back(dv::makeTrialRecord("trial " + std::to_string(i), e + Vector3d(0.1 * i, 0, 0), a, e, a));
    t.push_back(dv::makeTrialRecord("other", far, far + Vector3d(0, 0, 10), far, far + Vector3d(0, 0, 10)));
    t.push_back(dv::makeTrialRecord("other 2", far, far + Vector3d(0, 0, 10), far, far + Vector3d(0, 0, 10)));
    const auto labels = dv::siteLabels(t);
    ASSERT_EQ(labels.size(), t.size());
    EXPECT_EQ(labels[0], "trial 1 ... trial 5 (5 trials)");
    for (int i = 1; i < 5; ++i) EXPECT_EQ(labels[static_cast<std::size_t>(i)], "");
    EXPECT_EQ(labels[5], "other, other 2");
    EXPECT_EQ(labels[6], "");
}
