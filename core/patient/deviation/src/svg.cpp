// Hand-written inline SVG plots for the deviation report (no external resources; text escaped).
#include <Eigen/Geometry>
#include <algorithm>
#include <numbers>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "trident/deviation/plot_axes.hpp"
#include "trident/deviation/report.hpp"

namespace trident::deviation {
namespace {

std::string num(double v, int decimals = 1) { return axisLabel(v, decimals); }

int decimalsFor(double step) { return step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9)); }

class Svg {
public:
    Svg(double w, double h) : w_(w), h_(h) {}
    void line(double x1, double y1, double x2, double y2, const std::string& stroke, double width = 1.0,
              const std::string& dash = "") {
        s_ << "<line x1=\"" << num(x1) << "\" y1=\"" << num(y1) << "\" x2=\"" << num(x2) << "\" y2=\"" << num(y2)
           << "\" stroke=\"" << stroke << "\" stroke-width=\"" << num(width) << "\"";
        if (!dash.empty()) s_ << " stroke-dasharray=\"" << dash << "\"";
        s_ << "/>";
    }
    void rect(double x, double y, double w, double h, const std::string& fill, const std::string& title = "") {
        s_ << "<rect x=\"" << num(x) << "\" y=\"" << num(y) << "\" width=\"" << num(std::max(w, 0.0))
           << "\" height=\"" << num(std::max(h, 0.0)) << "\" fill=\"" << fill << "\">";
        if (!title.empty()) s_ << "<title>" << escapeXml(title) << "</title>";
        s_ << "</rect>";
    }
    void circle(double x, double y, double r, const std::string& fill, const std::string& stroke = "none") {
        s_ << "<circle cx=\"" << num(x) << "\" cy=\"" << num(y) << "\" r=\"" << num(r) << "\" fill=\"" << fill
           << "\" stroke=\"" << stroke << "\"/>";
    }
    void text(double x, double y, const std::string& t, const std::string& anchor = "start", double size = 11,
              const std::string& fill = "#222", double rotate = 0) {
        s_ << "<text x=\"" << num(x) << "\" y=\"" << num(y) << "\" font-size=\"" << num(size)
           << "\" text-anchor=\"" << anchor << "\" fill=\"" << fill << "\"";
        if (rotate != 0) s_ << " transform=\"rotate(" << num(rotate) << " " << num(x) << " " << num(y) << ")\"";
        s_ << ">" << escapeXml(t) << "</text>";
    }
    std::string str() const {
        std::ostringstream o;
        o << "<svg width=\"" << num(w_, 0) << "\" height=\"" << num(h_, 0) << "\" viewBox=\"0 0 " << num(w_, 0) << " "
          << num(h_, 0) << "\" font-family=\"sans-serif\" role=\"img\">" << s_.str() << "</svg>";
        return o.str();
    }

private:
    double w_, h_;
    std::ostringstream s_;
};

constexpr const char* kPlanned = "#d62728";
constexpr const char* kActual = "#1f5fbf";
constexpr const char* kPoints = "#2ca02c";

// One bar panel at (x0, y0) of size w x h.
void barPanel(Svg& svg, double x0, double y0, double w, double h, const std::string& title, const std::string& unit,
              const std::vector<std::string>& labels, const std::vector<double>& values, double paper_mean,
              const std::string& colour) {
    const double ml = 42, mr = 8, mt = 22, mb = 40;
    const double pw = w - ml - mr, ph = h - mt - mb;
    double vmax = paper_mean;
    double mean = 0;
    for (double v : values) {
        vmax = std::max(vmax, v);
        mean += v;
    }
    mean /= std::max<std::size_t>(values.size(), 1);
    const double step = niceStep(std::max(vmax, 1e-3) / 4.0);
    const double top = std::ceil(std::max(vmax, 1e-3) * 1.05 / step) * step;
    const int dec = decimalsFor(step);
    const auto yOf = [&](double v) { return y0 + mt + ph * (1.0 - v / top); };
    svg.text(x0 + ml + pw / 2, y0 + 14, title + " (" + unit + ")", "middle", 12);
    for (double t = 0; t <= top + step * 1e-6; t += step) {
        svg.line(x0 + ml, yOf(t), x0 + ml + pw, yOf(t), "#e4e4e4");
        svg.text(x0 + ml - 4, yOf(t) + 4, num(t, dec), "end", 10);
    }
    const std::size_t n = values.size();
    const double slot = pw / std::max<std::size_t>(n, 1);
    const std::size_t label_every = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(n * 22.0 / pw)));
    for (std::size_t i = 0; i < n; ++i) {
        const double bx = x0 + ml + slot * (static_cast<double>(i) + 0.15);
        svg.rect(bx, yOf(values[i]), slot * 0.7, yOf(0) - yOf(values[i]), colour,
                 labels[i] + ": " + num(values[i], 3) + " " + unit);
        if (i % label_every == 0) {
            const double lx = bx + slot * 0.35, ly = y0 + mt + ph + 12;
            std::string l = labels[i].size() > 10 ? labels[i].substr(0, 9) + "~" : labels[i];
            svg.text(lx, ly, l, "end", 9, "#222", -45);
        }
    }
    svg.line(x0 + ml, yOf(0), x0 + ml + pw, yOf(0), "#444");
    svg.line(x0 + ml, y0 + mt, x0 + ml, yOf(0), "#444");
    if (n > 0) {
        svg.line(x0 + ml, yOf(mean), x0 + ml + pw, yOf(mean), "#000", 1.5, "5,3");
        svg.text(x0 + ml + pw - 2, yOf(mean) - 3, "mean " + num(mean, 2), "end", 9);
    }
    if (std::isfinite(paper_mean)) {
        svg.line(x0 + ml, yOf(paper_mean), x0 + ml + pw, yOf(paper_mean), "#999", 1.5, "2,2");
        svg.text(x0 + ml + 2, yOf(paper_mean) - 3, "paper " + num(paper_mean, 2), "start", 9, "#777");
    }
}

struct View {
    std::string name, right_label, down_label;
    Eigen::Vector3d right, down;  // screen x and y (SVG y points down)
};

// One orthographic view of all axes and points, fitted into the panel; returns nothing, draws.
void axesPanel(Svg& svg, double x0, double y0, double w, double h, const View& view,
               const std::vector<TrialRecord>& trials) {
    const double m = 18, mt = 22, mb = 34;
    const auto project = [&](const Eigen::Vector3d& p) { return Eigen::Vector2d(p.dot(view.right), p.dot(view.down)); };
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    const auto grow = [&](const Eigen::Vector3d& p) {
        const auto q = project(p);
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
    };
    for (const auto& t : trials) {
        grow(t.planned_entry);
        grow(t.planned_apex);
        grow(t.actual_entry);
        grow(t.actual_apex);
        for (const auto& p : t.points) grow(p);
    }
    if (trials.empty()) lo = hi = Eigen::Vector2d::Zero();
    const Eigen::Vector2d span = (hi - lo).cwiseMax(1.0);
    const double pw = w - 2 * m, ph = h - mt - mb;
    const double scale = std::min(pw / span.x(), ph / span.y());  // px per mm, same on both axes
    const Eigen::Vector2d mid = (lo + hi) / 2;
    const auto sx = [&](const Eigen::Vector3d& p) { return x0 + w / 2 + (project(p).x() - mid.x()) * scale; };
    const auto sy = [&](const Eigen::Vector3d& p) { return y0 + mt + ph / 2 + (project(p).y() - mid.y()) * scale; };
    svg.rect(x0 + 1, y0 + 1, w - 2, h - 2, "#fafafa");
    svg.text(x0 + w / 2, y0 + 15, view.name, "middle", 12);
    for (const auto& t : trials) {
        for (const auto& p : t.points) svg.circle(sx(p), sy(p), 1.8, kPoints);
        svg.line(sx(t.planned_entry), sy(t.planned_entry), sx(t.planned_apex), sy(t.planned_apex), kPlanned, 2);
        svg.circle(sx(t.planned_entry), sy(t.planned_entry), 2.5, "white", kPlanned);
        svg.line(sx(t.actual_entry), sy(t.actual_entry), sx(t.actual_apex), sy(t.actual_apex), kActual, 1.5);
        svg.circle(sx(t.actual_entry), sy(t.actual_entry), 2.5, "white", kActual);
    }
    // Scale bar: a nice length near a quarter of the panel width.
    const double bar_mm = niceStep(pw / 4 / scale);
    const double bx = x0 + m, by = y0 + h - 12;
    svg.line(bx, by, bx + bar_mm * scale, by, "#000", 2);
    svg.text(bx + bar_mm * scale / 2, by - 4, num(bar_mm, decimalsFor(bar_mm)) + " mm", "middle", 10);
    svg.text(x0 + w - m, y0 + h - 20, "right: " + view.right_label, "end", 9, "#555");
    svg.text(x0 + w - m, y0 + h - 8, "down: " + view.down_label, "end", 9, "#555");
}

}  // namespace

std::string deviationBarChartSvg(const std::vector<TrialRecord>& trials) {
    const auto series = deviationSeries(trials);
    const auto& labels = series.labels;
    const auto paper = referenceRows().front();
    const double pw = 300, ph = 230;
    Svg svg(3 * pw, ph);
    barPanel(svg, 0, 0, pw, ph, "Entry deviation", "mm", labels, series.entry_mm, paper.entry_mean, "#4c78a8");
    barPanel(svg, pw, 0, pw, ph, "Exit deviation", "mm", labels, series.exit_mm, paper.exit_mean, "#f58518");
    barPanel(svg, 2 * pw, 0, pw, ph, "Angle deviation", "deg", labels, series.angle_deg, paper.angle_mean, "#54a24b");
    return svg.str();
}

std::string planVsActualSvg(const std::vector<TrialRecord>& trials) {
    // Oblique view from the patient's left, anterior and above (LPS: +x left, +y posterior, +z superior),
    // azimuth 45 deg, elevation 30 deg; superior is up on the screen.
    const double az = 45.0 * std::numbers::pi / 180.0, el = 30.0 * std::numbers::pi / 180.0;
    const Eigen::Vector3d toward_viewer(std::cos(el) * std::sin(az), -std::cos(el) * std::cos(az), std::sin(el));
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d up = (z - z.dot(toward_viewer) * toward_viewer).normalized();
    const Eigen::Vector3d right = up.cross(toward_viewer).normalized();
    const std::vector<View> views = {
        {"Oblique (az 45, el 30)", "view plane", "view plane", right, -up},
        {"Axial-like (x-y)", "+x (L)", "+y (P)", Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()},
        {"Sagittal-like (y-z)", "+y (P)", "-z (I)", Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ()},
    };
    const double pw = 320, ph = 320, legend = 22;
    Svg svg(3 * pw, ph + legend);
    for (std::size_t i = 0; i < views.size(); ++i) axesPanel(svg, static_cast<double>(i) * pw, 0, pw, ph, views[i], trials);
    const double ly = ph + 15;
    svg.line(10, ly - 4, 40, ly - 4, kPlanned, 2);
    svg.text(45, ly, "planned axis (circle: entry)");
    svg.line(230, ly - 4, 260, ly - 4, kActual, 1.5);
    svg.text(265, ly, "actual axis (circle: entry)");
    svg.circle(460, ly - 4, 2.5, kPoints);
    svg.text(468, ly, "measured points");
    return svg.str();
}

std::string lateralTargetSvg(const std::vector<TrialRecord>& trials) {
    struct Offset {
        Eigen::Vector2d entry, apex;
        std::string label;
    };
    std::vector<Offset> offsets;
    double rmax = 0.0;
    for (const auto& t : trials) {
        const Eigen::Vector3d u = (t.planned_apex - t.planned_entry).normalized();
        const Eigen::Vector3d ref = std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
        const Eigen::Vector3d e1 = (ref - ref.dot(u) * u).normalized();
        const Eigen::Vector3d e2 = u.cross(e1);
        const Eigen::Vector3d de = t.actual_entry - t.planned_entry, da = t.actual_apex - t.planned_apex;
        Offset o{{de.dot(e1), de.dot(e2)}, {da.dot(e1), da.dot(e2)}, t.label};
        rmax = std::max({rmax, o.entry.norm(), o.apex.norm()});
        offsets.push_back(o);
    }
    const double extent = std::max(1.0, rmax * 1.15);
    const double size = 360, c = size / 2, r_px = size / 2 - 24, scale = r_px / extent;
    Svg svg(size + 170, size);
    svg.rect(1, 1, size - 2, size - 2, "#fafafa");
    svg.line(c - r_px, c, c + r_px, c, "#bbb");
    svg.line(c, c - r_px, c, c + r_px, "#bbb");
    for (double ring : {0.5, 1.0, 2.0, 3.0, 5.0}) {
        if (ring > extent) break;
        svg.circle(c, c, ring * scale, "none", "#aaa");
        svg.text(c + ring * scale * 0.707 + 2, c - ring * scale * 0.707 - 2, num(ring, 1) + " mm", "start", 9, "#777");
    }
    for (const auto& o : offsets) {
        const double ex = c + o.entry.x() * scale, ey = c - o.entry.y() * scale;
        const double ax = c + o.apex.x() * scale, ay = c - o.apex.y() * scale;
        svg.line(ex, ey, ax, ay, "#ccc", 0.8);
        svg.circle(ex, ey, 3.5, "#e45756");
        svg.rect(ax - 3, ay - 3, 6, 6, "#4c78a8", o.label);
    }
    svg.text(c, 14, "across the planned axis (mm)", "middle", 11);
    svg.circle(size + 15, 30, 3.5, "#e45756");
    svg.text(size + 25, 34, "entry offset");
    svg.rect(size + 12, 47, 6, 6, "#4c78a8");
    svg.text(size + 25, 54, "apex offset");
    svg.text(size + 10, 80, "axes: e1 = image x (or y)", "start", 9, "#555");
    svg.text(size + 10, 92, "made perpendicular to the plan;", "start", 9, "#555");
    svg.text(size + 10, 104, "e2 = axis x e1", "start", 9, "#555");
    return svg.str();
}

double niceStep(double raw) {
    if (!(raw > 0)) return 1.0;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    const double f = raw / p;
    return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * p;
}

std::string axisLabel(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

DeviationSeries deviationSeries(const std::vector<TrialRecord>& trials) {
    DeviationSeries s;
    for (const auto& t : trials) {
        s.labels.push_back(t.label);
        s.entry_mm.push_back(t.deviation.entry_mm);
        s.exit_mm.push_back(t.deviation.exit_mm);
        s.angle_deg.push_back(t.deviation.angle_deg);
    }
    return s;
}

std::vector<std::string> siteLabels(const std::vector<TrialRecord>& trials) {
    std::vector<std::string> out(trials.size());
    std::vector<bool> taken(trials.size(), false);
    for (std::size_t i = 0; i < trials.size(); ++i) {
        if (taken[i]) continue;
        std::vector<std::size_t> site;
        for (std::size_t j = i; j < trials.size(); ++j) {
            if (!taken[j] && (trials[j].planned_entry - trials[i].planned_entry).norm() < 1.0) {
                taken[j] = true;
                site.push_back(j);
            }
        }
        std::string text = trials[i].label;
        if (site.size() > 3) {
            text.append(" ... ").append(trials[site.back()].label);
            text.append(" (").append(std::to_string(site.size())).append(" trials)");
        } else {
            for (std::size_t k = 1; k < site.size(); ++k) text.append(", ").append(trials[site[k]].label);
        }
        out[i] = text;
    }
    return out;
}

}  // namespace trident::deviation
