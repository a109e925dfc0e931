#pragma once
// Deviation reports: report.json, report.csv and a self-contained report.html (inline SVG plots, or PNG
// plots rendered elsewhere and embedded as data URIs; no external scripts, fonts or images), in the
// paper's Table 1 layout with the reference rows beside ours. HtmlReport is composable: the simulated
// experiment adds its own sections to the same page. This library draws no pixels itself: the VTK
// renderer (core/platform/report_render) hands its PNGs in as ReportPlots, so the maths stays free of VTK and X.
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trident/deviation/deviation.hpp"

namespace trident::deviation {

struct TrialRecord {
    std::string label;
    Eigen::Vector3d planned_entry = Eigen::Vector3d::Zero();
    Eigen::Vector3d planned_apex = Eigen::Vector3d::Zero();
    Eigen::Vector3d actual_entry = Eigen::Vector3d::Zero();
    Eigen::Vector3d actual_apex = Eigen::Vector3d::Zero();
    Deviation deviation;
    // Optional: the measured points the actual axis was fitted to, and that fit.
    std::vector<Eigen::Vector3d> points;
    std::optional<LineFit> fit;
    double implant_diameter_mm = 0.0;  // the planned implant's diameter; 0 = not known (3D snapshot only)
};

// A plot rendered as PNG (core/platform/report_render), written beside the report and embedded in the HTML.
struct PngFigure {
    std::string file;     // name in the report folder, e.g. "plot_deviations.png"
    std::string caption;  // shown under the image (escaped)
    std::string png;      // the encoded PNG file
};

// Which renderer drew the plots and why; stated in report.html and report.json ("plots").
struct ReportPlots {
    std::string renderer = "svg";  // "vtk" (the PNG figures) or "svg" (the built-in inline SVG)
    std::string reason = "built-in SVG plots";
    std::vector<PngFigure> figures;  // in page order; empty: the inline SVG plots
};

// A record with its deviation computed (computeDeviation's errors apply).
TrialRecord makeTrialRecord(std::string label, const Eigen::Vector3d& planned_entry,
                            const Eigen::Vector3d& planned_apex, const Eigen::Vector3d& actual_entry,
                            const Eigen::Vector3d& actual_apex);

// Text escaped for HTML and SVG (& < > " ').
std::string escapeXml(const std::string& text);
// RFC 4648 base64 (with padding), for data URIs.
std::string base64(std::string_view bytes);

class HtmlReport {
public:
    explicit HtmlReport(std::string title);
    void addHeading(const std::string& text);  // a section heading (h2)
    void addParagraph(const std::string& text);
    void addTable(const std::string& caption, const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows);
    void addSvg(const std::string& caption, const std::string& svg);
    // A PNG embedded as a data: URI (the page stays self-contained); `alt` is its text alternative.
    void addPng(const std::string& caption, const std::string& png, const std::string& alt);
    void addRawHtml(const std::string& html);  // trusted markup, inserted as is
    std::string str() const;
    void write(const std::filesystem::path& file) const;  // throws trident::Error if it cannot be written

private:
    std::string title_;
    std::string body_;
};

// Per-trial bars of entry, exit (mm) and angle (degrees), each panel with the series mean and the
// paper's mean as lines.
std::string deviationBarChartSvg(const std::vector<TrialRecord>& trials);
// 3D snapshot: oblique (isometric) projection of the planned (red) and actual (blue) axes and the
// measured points (green), with a scale bar; beside it axial-like (x-y) and sagittal-like (y-z)
// orthographic views.
std::string planVsActualSvg(const std::vector<TrialRecord>& trials);
// Entry and apex offsets of the actual axis across the planned axis (each trial in its plan's
// frame), with 0.5 / 1 / 2 mm rings.
std::string lateralTargetSvg(const std::vector<TrialRecord>& trials);

// The pieces of writeReport, for callers that compose their own outputs. `plots` selects the figures
// (default: the inline SVG ones) and is stated in the page and in the JSON's "plots":
// {"renderer", "reason", "files"}.
nlohmann::json reportJson(const std::vector<TrialRecord>& trials, const nlohmann::json& parameters = {},
                          const ReportPlots& plots = {});
std::string reportCsv(const std::vector<TrialRecord>& trials);
HtmlReport reportHtml(const std::vector<TrialRecord>& trials, const nlohmann::json& parameters = {},
                      const std::string& title = "Trident deviation report", const ReportPlots& plots = {});

// Writes each PNG figure of `plots` into out_dir under its file name (a plain name, else trident::Error).
void writeFigures(const ReportPlots& plots, const std::filesystem::path& out_dir);

// Writes out_dir/report.json ({"trials": [...], "summary": {...}, "parameters": ..., "reference": [...]}),
// out_dir/report.csv (one row per trial, then mean / std / population_std / max rows) and
// out_dir/report.html (and the PNG figures of `plots`, by their file names); creates out_dir. `extend`
// (or `extras`) may add sections to the HTML before it is written.
// Throws trident::ConfigError for an empty trial list, trident::Error if a file cannot be written.
void writeReport(const std::vector<TrialRecord>& trials, const std::filesystem::path& out_dir,
                 const nlohmann::json& parameters = {});
void writeReport(const std::vector<TrialRecord>& trials, const std::filesystem::path& out_dir,
                 const nlohmann::json& parameters, const std::function<void(HtmlReport&)>& extend);
// What a caller adds to a report: the page title, top-level fields of report.json (each replaces the
// report's own field of that name) and sections of report.html after the plots.
struct ReportExtras {
    std::string title = "Trident deviation report";
    nlohmann::json json = nlohmann::json::object();
    std::function<void(HtmlReport&)> extend;
};
void writeReport(const std::vector<TrialRecord>& trials, const std::filesystem::path& out_dir,
                 const nlohmann::json& parameters, const ReportExtras& extras, const ReportPlots& plots = {});

}  // namespace trident::deviation
