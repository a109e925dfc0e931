// report.json, report.csv and the self-contained report.html.
#include "trident/deviation/report.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <system_error>

#include "trident/sdk/errors.hpp"

namespace trident::deviation {
namespace {

std::string fmt(double v, int decimals = 3) {
    if (!std::isfinite(v)) return "\u2014";  // em dash: not published
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

nlohmann::json vec(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

nlohmann::json numberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json statsJson(const Stats& s) {
    return {{"mean", s.mean}, {"std", s.std}, {"population_std", s.population_std}, {"max", s.max}, {"n", s.n}};
}

SeriesSummary summaryOf(const std::vector<TrialRecord>& trials) {
    std::vector<Deviation> d;
    for (const auto& t : trials) d.push_back(t.deviation);
    return summarize(d);
}

std::string csvField(const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

void writeText(const std::filesystem::path& file, const std::string& text) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(file.string() + ": cannot be opened for writing");
    out << text;
    out.close();
    if (!out) throw Error(file.string() + ": writing failed");
}

std::string pointText(const Eigen::Vector3d& p) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "(%.2f, %.2f, %.2f)", p.x(), p.y(), p.z());
    return buf;
}

}  // namespace

TrialRecord makeTrialRecord(std::string label, const Eigen::Vector3d& planned_entry,
                            const Eigen::Vector3d& planned_apex, const Eigen::Vector3d& actual_entry,
                            const Eigen::Vector3d& actual_apex) {
    TrialRecord r;
    r.label = std::move(label);
    r.planned_entry = planned_entry;
    r.planned_apex = planned_apex;
    r.actual_entry = actual_entry;
    r.actual_apex = actual_apex;
    r.deviation = computeDeviation(planned_entry, planned_apex, actual_entry, actual_apex);
    return r;
}

std::string escapeXml(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            case '\'': out += "&#39;"; break;
            default: out += c;
        }
    }
    return out;
}

std::string base64(std::string_view bytes) {
    static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const auto a = static_cast<unsigned char>(bytes[i]), b = static_cast<unsigned char>(bytes[i + 1]),
                   c = static_cast<unsigned char>(bytes[i + 2]);
        out += kAlphabet[a >> 2];
        out += kAlphabet[((a & 0x03) << 4) | (b >> 4)];
        out += kAlphabet[((b & 0x0f) << 2) | (c >> 6)];
        out += kAlphabet[c & 0x3f];
    }
    if (i < bytes.size()) {
        const auto a = static_cast<unsigned char>(bytes[i]);
        const auto b = i + 1 < bytes.size() ? static_cast<unsigned char>(bytes[i + 1]) : 0u;
        out += kAlphabet[a >> 2];
        out += kAlphabet[((a & 0x03) << 4) | (b >> 4)];
        out += i + 1 < bytes.size() ? kAlphabet[(b & 0x0f) << 2] : '=';
        out += '=';
    }
    return out;
}

HtmlReport::HtmlReport(std::string title) : title_(std::move(title)) {}

void HtmlReport::addHeading(const std::string& text) { body_ += "<h2>" + escapeXml(text) + "</h2>\n"; }

void HtmlReport::addParagraph(const std::string& text) { body_ += "<p>" + escapeXml(text) + "</p>\n"; }

void HtmlReport::addTable(const std::string& caption, const std::vector<std::string>& header,
                          const std::vector<std::vector<std::string>>& rows) {
    std::string t = "<table>\n<caption>" + escapeXml(caption) + "</caption>\n<thead><tr>";
    for (const auto& h : header) t += "<th>" + escapeXml(h) + "</th>";
    t += "</tr></thead>\n<tbody>\n";
    for (const auto& row : rows) {
        t += "<tr>";
        for (const auto& cell : row) t += "<td>" + escapeXml(cell) + "</td>";
        t += "</tr>\n";
    }
    body_ += t + "</tbody>\n</table>\n";
}

void HtmlReport::addSvg(const std::string& caption, const std::string& svg) {
    body_ += "<figure>\n" + svg + "\n<figcaption>" + escapeXml(caption) + "</figcaption>\n</figure>\n";
}

void HtmlReport::addPng(const std::string& caption, const std::string& png, const std::string& alt) {
    body_ += "<figure>\n<img alt=\"" + escapeXml(alt) + "\" src=\"data:image/png;base64," + base64(png) +
             "\">\n<figcaption>" + escapeXml(caption) + "</figcaption>\n</figure>\n";
}

void HtmlReport::addRawHtml(const std::string& html) { body_ += html + "\n"; }

std::string HtmlReport::str() const {
    return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + escapeXml(title_) +
           "</title>\n<style>\n"
           "body{font-family:sans-serif;margin:24px;color:#222;max-width:1100px}\n"
           "table{border-collapse:collapse;margin:12px 0}\n"
           "caption{text-align:left;font-weight:bold;padding:4px 0}\n"
           "th,td{border:1px solid #bbb;padding:3px 8px;text-align:right}\n"
           "th:first-child,td:first-child{text-align:left}\n"
           "thead{background:#eee}\n"
           "figure{margin:16px 0}\nfigcaption{font-size:90%;color:#444}\nimg{max-width:100%;height:auto}\n"
           "</style>\n</head>\n<body>\n<h1>" +
           escapeXml(title_) + "</h1>\n" + body_ + "</body>\n</html>\n";
}

void HtmlReport::write(const std::filesystem::path& file) const { writeText(file, str()); }

nlohmann::json reportJson(const std::vector<TrialRecord>& trials, const nlohmann::json& parameters,
                          const ReportPlots& plots) {
    nlohmann::json j;
    j["trials"] = nlohmann::json::array();
    for (const auto& t : trials) {
        const auto& d = t.deviation;
        nlohmann::json tj{{"label", t.label},
                          {"entry_mm", d.entry_mm},
                          {"exit_mm", d.exit_mm},
                          {"angle_deg", d.angle_deg},
                          {"depth_mm", d.depth_mm},
                          {"lateral_entry_mm", d.lateral_entry_mm},
                          {"lateral_exit_mm", d.lateral_exit_mm},
                          {"planned_entry_mm", vec(t.planned_entry)},
                          {"planned_apex_mm", vec(t.planned_apex)},
                          {"actual_entry_mm", vec(t.actual_entry)},
                          {"actual_apex_mm", vec(t.actual_apex)}};
        if (t.fit) {
            tj["fit"] = {{"points", t.fit->points},
                         {"rms_mm", t.fit->rms_mm},
                         {"centroid_mm", vec(t.fit->centroid)},
                         {"direction", vec(t.fit->direction)}};
        }
        j["trials"].push_back(tj);
    }
    const auto s = summaryOf(trials);
    j["summary"] = {{"entry", statsJson(s.entry)},
                    {"exit", statsJson(s.exit)},
                    {"angle", statsJson(s.angle)},
                    {"depth", statsJson(s.depth)},
                    {"lateral_entry", statsJson(s.lateral_entry)},
                    {"lateral_exit", statsJson(s.lateral_exit)}};
    j["parameters"] = parameters.is_null() ? nlohmann::json::object() : parameters;
    j["reference"] = nlohmann::json::array();
    for (const auto& r : referenceRows()) {
        j["reference"].push_back({{"source", r.source},
                                  {"entry_mean", numberOrNull(r.entry_mean)},
                                  {"entry_std", numberOrNull(r.entry_std)},
                                  {"exit_mean", numberOrNull(r.exit_mean)},
                                  {"exit_std", numberOrNull(r.exit_std)},
                                  {"angle_mean", numberOrNull(r.angle_mean)},
                                  {"angle_std", numberOrNull(r.angle_std)},
                                  {"note", r.note}});
    }
    nlohmann::json files = nlohmann::json::array();
    for (const auto& f : plots.figures) files.push_back(f.file);
    j["plots"] = {{"renderer", plots.renderer}, {"reason", plots.reason}, {"files", files}};
    return j;
}

std::string reportCsv(const std::vector<TrialRecord>& trials) {
    std::ostringstream o;
    o << "row,label,entry_mm,exit_mm,angle_deg,depth_mm,lateral_entry_mm,lateral_exit_mm\n";
    const auto f6 = [](double v) { return fmt(v, 6); };
    for (const auto& t : trials) {
        const auto& d = t.deviation;
        o << "trial," << csvField(t.label) << "," << f6(d.entry_mm) << "," << f6(d.exit_mm) << "," << f6(d.angle_deg)
          << "," << f6(d.depth_mm) << "," << f6(d.lateral_entry_mm) << "," << f6(d.lateral_exit_mm) << "\n";
    }
    const auto s = summaryOf(trials);
    const std::vector<const Stats*> cols = {&s.entry, &s.exit, &s.angle, &s.depth, &s.lateral_entry, &s.lateral_exit};
    const auto row = [&](const char* name, auto get) {
        o << name << ",";
        for (const Stats* c : cols) o << "," << get(*c);
        o << "\n";
    };
    row("mean", [&](const Stats& x) { return f6(x.mean); });
    row("std", [&](const Stats& x) { return f6(x.std); });
    row("population_std", [&](const Stats& x) { return f6(x.population_std); });
    row("max", [&](const Stats& x) { return f6(x.max); });
    row("n", [&](const Stats& x) { return std::to_string(x.n); });
    return o.str();
}

HtmlReport reportHtml(const std::vector<TrialRecord>& trials, const nlohmann::json& parameters,
                      const std::string& title, const ReportPlots& plots) {
    HtmlReport html(title);
    const auto s = summaryOf(trials);
    html.addParagraph(
        "Deviations of the actual implant axes from their plans, as in Bi et al. 2022 (Fig. 9c, Table 1): entry "
        "deviation = distance between the planned and actual entry points; exit deviation = distance between the "
        "planned and actual apex points; angle deviation = angle between the planned and actual axes. Depth is the "
        "apex offset along the planned axis (+ = deeper than planned); lateral offsets are perpendicular to it.");

    // Table 1 layout: one row per trial, then Mean and Std.
    std::vector<std::vector<std::string>> rows;
    for (const auto& t : trials) {
        const auto& d = t.deviation;
        rows.push_back({t.label, fmt(d.entry_mm), fmt(d.exit_mm), fmt(d.angle_deg, 2), fmt(d.depth_mm),
                        fmt(d.lateral_entry_mm), fmt(d.lateral_exit_mm)});
    }
    const auto statRow = [&](const std::string& name, auto get, int angle_decimals) {
        rows.push_back({name, fmt(get(s.entry)), fmt(get(s.exit)), fmt(get(s.angle), angle_decimals),
                        fmt(get(s.depth)), fmt(get(s.lateral_entry)), fmt(get(s.lateral_exit))});
    };
    statRow("Mean", [](const Stats& x) { return x.mean; }, 2);
    statRow("Std (n-1)", [](const Stats& x) { return x.std; }, 3);
    statRow("Std (n, as paper Table 1)", [](const Stats& x) { return x.population_std; }, 3);
    statRow("Worst", [](const Stats& x) { return x.max; }, 2);
    html.addTable("Table 1 layout: resulting deviations (n = " + std::to_string(s.entry.n) + ")",
                  {"Groups", "Entry Deviation (mm)", "Exit Deviation (mm)", "Angle Deviation (degree)", "Depth (mm)",
                   "Lateral entry (mm)", "Lateral exit (mm)"},
                  rows);

    std::vector<std::vector<std::string>> ref;
    const auto pm = [](double mean, double sd, int dec) {
        if (!std::isfinite(mean)) return std::string("\u2014");
        return fmt(mean, dec) + (std::isfinite(sd) ? " \u00b1 " + fmt(sd, dec) : "");
    };
    ref.push_back({"Trident, this report (n = " + std::to_string(s.entry.n) + ")", pm(s.entry.mean, s.entry.std, 3),
                   pm(s.exit.mean, s.exit.std, 3), pm(s.angle.mean, s.angle.std, 2),
                   "mean \u00b1 std (n-1); std (n): " + fmt(s.entry.population_std) + " / " +
                       fmt(s.exit.population_std) + " / " + fmt(s.angle.population_std, 2) + "; worst " +
                       fmt(s.entry.max) + " / " + fmt(s.exit.max) + " / " + fmt(s.angle.max, 2)});
    for (const auto& r : referenceRows()) {
        ref.push_back({r.source, pm(r.entry_mean, r.entry_std, 3), pm(r.exit_mean, r.exit_std, 3),
                       pm(r.angle_mean, r.angle_std, 2), r.note});
    }
    html.addTable("Beside published figures (paper Tables 1-2, BRIEF section 7)",
                  {"Source", "Entry (mm)", "Exit (mm)", "Angle (degree)", "Note"}, ref);

    html.addParagraph("Plots: " + std::string(plots.renderer == "vtk" ? "VTK, rendered off-screen to PNG"
                                                                      : "built-in SVG") +
                      " (renderer \"" + plots.renderer + "\"; " + plots.reason + ").");
    if (!plots.figures.empty()) {
        for (const auto& f : plots.figures) html.addPng(f.caption, f.png, f.caption);
    } else {
        html.addSvg("Per-trial deviations; dashed black: this series' mean, dotted grey: the paper's mean (Table 1).",
                    deviationBarChartSvg(trials));
        html.addSvg("Plan vs actual: planned axes (red), actual axes (blue) and measured points (green), in the "
                    "image frame (LPS, mm). Orthographic views; the scale bar holds in each view's plane.",
                    planVsActualSvg(trials));
        html.addSvg("Entry (red) and apex (blue) offsets across the planned axis, each trial in its plan's frame.",
                    lateralTargetSvg(trials));
    }

    std::vector<std::vector<std::string>> pts;
    for (const auto& t : trials) {
        pts.push_back({t.label, pointText(t.planned_entry), pointText(t.planned_apex), pointText(t.actual_entry),
                       pointText(t.actual_apex), t.fit ? std::to_string(t.fit->points) : "given",
                       t.fit ? fmt(t.fit->rms_mm) : "\u2014"});
    }
    html.addTable("Points (image frame, mm)",
                  {"Trial", "Planned entry", "Planned apex", "Actual entry", "Actual apex", "Fitted points",
                   "Fit RMS (mm)"},
                  pts);

    std::vector<std::vector<std::string>> prm;
    if (parameters.is_object() || parameters.is_array()) {
        const auto flat = parameters.flatten();  // kept alive: items() refers to it
        for (const auto& [key, value] : flat.items()) prm.push_back({key, value.dump()});
    } else if (!parameters.is_null()) {
        prm.push_back({"/", parameters.dump()});
    }
    if (!prm.empty()) html.addTable("Parameters", {"Parameter", "Value"}, prm);
    return html;
}

void writeFigures(const ReportPlots& plots, const std::filesystem::path& out_dir) {
    for (const auto& f : plots.figures) {
        if (f.file.empty() || std::filesystem::path(f.file).filename() != f.file)
            throw Error("report: figure file name \"" + f.file + "\" is not a plain file name");
        writeText(out_dir / f.file, f.png);
    }
}

void writeReport(const std::vector<TrialRecord>& trials, const std::filesystem::path& out_dir,
                 const nlohmann::json& parameters) {
    writeReport(trials, out_dir, parameters, ReportExtras{});
}

void writeReport(const std::vector<TrialRecord>& trials, const std::filesystem::path& out_dir,
                 const nlohmann::json& parameters, const std::function<void(HtmlReport&)>& extend) {
    ReportExtras extras;
    extras.extend = extend;
    writeReport(trials, out_dir, parameters, extras);
}

void writeReport(const std::vector<TrialRecord>& trials, const std::filesystem::path& out_dir,
                 const nlohmann::json& parameters, const ReportExtras& extras, const ReportPlots& plots) {
    if (trials.empty()) throw ConfigError("", "report: no trials to report");
    if (!extras.json.is_object()) throw ConfigError("", "report: the added JSON fields must be an object");
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec || !std::filesystem::is_directory(out_dir))
        throw Error(out_dir.string() + ": cannot create the report folder" + (ec ? " (" + ec.message() + ")" : ""));
    writeFigures(plots, out_dir);
    auto json = reportJson(trials, parameters, plots);
    for (const auto& [key, value] : extras.json.items()) json[key] = value;
    writeText(out_dir / "report.json", json.dump(2) + "\n");
    writeText(out_dir / "report.csv", reportCsv(trials));
    auto html = reportHtml(trials, parameters, extras.title, plots);
    if (extras.extend) extras.extend(html);
    html.write(out_dir / "report.html");
}

}  // namespace trident::deviation
