// deviation_report: core/patient/deviation as a Reporter (entry / exit / angle deviation, paper Fig. 9c and
// Table 1; report.json, report.csv and a self-contained report.html with VTK or SVG plots).
#include <fstream>
#include <sstream>

#include "trident/deviation/deviation.hpp"
#include "trident/deviation/report.hpp"
#include "trident/report_render/report_render.hpp"
#include "trident/sdk/sdk.hpp"

namespace {

class DeviationReporter final : public trident::Reporter {
public:
    void configure(const trident::PluginConfig& config) override {
        const trident::PluginParams params(config);
        const auto& root = params.root();
        root.expectObject({"parameters", "plots", "figures", "title", "json", "sections"});
        parameters_ = root.has("parameters") ? root.child("parameters").node() : nlohmann::json::object();
        // What the caller adds (the experiment's budget, a case's registration): the page title, top-level
        // fields of report.json, and sections of report.html after the figures.
        title_ = root.optionalString("title").value_or("Trident deviation report");
        json_ = root.has("json") ? root.child("json").node() : nlohmann::json::object();
        sections_.clear();
        for (const auto& section : root.array("sections", false)) sections_.push_back(readSection(section));
        // "plots": "auto" (VTK, else SVG with the reason), "vtk" or "svg"; as `trident report --plots`.
        if (root.has("plots"))
            plot_mode_ = trident::report_render::parsePlotMode(root.requiredString("plots"), root.where("plots"));
        // "figures": [{"file": PNG, "caption": "..."}]: pictures of the measurement (e.g. the post-operative
        // evaluation's fused slices), embedded in report.html after the plots.
        figures_.clear();
        for (const auto& f : root.array("figures", false)) {
            f.expectObject({"file", "caption"});
            figures_.push_back({params.resolve(f.requiredString("file")), f.optionalString("caption").value_or("")});
        }
    }

    std::vector<trident::TrialDeviation> report(const std::vector<trident::Trial>& trials,
                                                const std::filesystem::path& out_dir) override {
        namespace dv = trident::deviation;
        std::vector<dv::TrialRecord> records;
        std::vector<trident::TrialDeviation> out;
        for (std::size_t i = 0; i < trials.size(); ++i) {
            const auto& t = trials[i];
            const std::string label = t.label.empty() ? "trial " + std::to_string(i + 1) : t.label;
            try {
                records.push_back(dv::makeTrialRecord(label, t.plan.entry_mm, t.plan.apex_mm, t.actual_entry_mm,
                                                      t.actual_apex_mm));
                records.back().implant_diameter_mm = t.plan.implant.diameter_mm;
                if (!t.actual_points_mm.empty()) {
                    records.back().points = t.actual_points_mm;
                    records.back().fit = dv::fitLine(t.actual_points_mm);
                }
            } catch (const trident::ConfigError& e) {
                throw trident::ConfigError("trial " + std::to_string(i) + " (" + label + ")", e.what());
            }
            const auto& d = records.back().deviation;
            out.push_back({label, d.entry_mm, d.exit_mm, d.angle_deg, d.depth_mm});
        }
        trident::report_render::RenderOptions render;
        render.mode = plot_mode_;
        const auto plots = records.empty() ? dv::ReportPlots{} : trident::report_render::renderPlots(records, render);
        dv::ReportExtras extras;
        extras.title = title_;
        extras.json = json_;
        extras.extend = [this](dv::HtmlReport& html) {
            if (!figures_.empty()) html.addHeading("Measurement");
            for (const auto& [file, caption] : figures_) {
                std::ifstream in(file, std::ios::binary);
                if (!in) throw trident::ConfigError(file.string(), "figure cannot be read");
                std::ostringstream png;
                png << in.rdbuf();
                html.addPng(caption, png.str(), caption.empty() ? file.filename().string() : caption);
            }
            for (const auto& s : sections_) {
                if (!s.heading.empty()) html.addHeading(s.heading);
                if (!s.columns.empty()) html.addTable(s.caption, s.columns, s.rows);
                if (!s.paragraph.empty()) html.addParagraph(s.paragraph);
            }
        };
        dv::writeReport(records, out_dir, parameters_, extras, plots);
        return out;
    }

private:
    // {"heading": H, "caption": C, "columns": [...], "rows": [[...], ...]} or {"heading": H, "paragraph": P};
    // cells are strings (may be empty), every row as long as the columns.
    struct Section {
        std::string heading, caption, paragraph;
        std::vector<std::string> columns;
        std::vector<std::vector<std::string>> rows;
    };
    static Section readSection(const trident::ParamReader& r) {
        r.expectObject({"heading", "caption", "columns", "rows", "paragraph"});
        Section s;
        s.heading = r.optionalString("heading").value_or("");
        s.caption = r.optionalString("caption").value_or("");
        s.paragraph = r.optionalString("paragraph").value_or("");
        for (const auto& c : r.array("columns", false)) s.columns.push_back(c.asString());
        for (const auto& row : r.array("rows", false)) {
            const auto& cells = row.node();
            const auto expected = "expected an array of " + std::to_string(s.columns.size()) + " strings (the columns)";
            if (!cells.is_array() || cells.size() != s.columns.size())
                row.failHere(expected + ", got " + trident::describeJson(cells));
            std::vector<std::string> texts;
            for (const auto& c : cells) {
                if (!c.is_string()) row.failHere(expected + ", got " + trident::describeJson(c) + " in it");
                texts.push_back(c.get<std::string>());
            }
            s.rows.push_back(std::move(texts));
        }
        if (s.columns.empty() && !s.rows.empty()) r.fail("columns", "expected the columns of the rows");
        if (s.columns.empty() && s.paragraph.empty() && s.heading.empty())
            r.failHere("expected a table (columns, rows), a paragraph or a heading");
        return s;
    }

    nlohmann::json parameters_ = nlohmann::json::object();
    std::string title_;
    nlohmann::json json_ = nlohmann::json::object();
    std::vector<Section> sections_;
    trident::report_render::PlotMode plot_mode_ = trident::report_render::PlotMode::Auto;
    std::vector<std::pair<std::filesystem::path, std::string>> figures_;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"deviation_report", "0.1.0",
                  "Entry, exit and angle deviation of trials from their plans (JSON, CSV, self-contained HTML)"};
    d.factories.reporter = trident::makeFactory<trident::Reporter, DeviationReporter>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
