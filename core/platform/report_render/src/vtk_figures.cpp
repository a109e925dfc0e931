// The report's figures rendered with VTK off-screen (charts through vtkContextView, the 3D snapshot
// through vtkRenderer), read back with vtkWindowToImageFilter and encoded by vtkPNGWriter in memory.
#include <vtkActor.h>
#include <vtkAxis.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkCoordinate.h>
#include <vtkCylinderSource.h>
#include <vtkDoubleArray.h>
#include <vtkLineSource.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotBar.h>
#include <vtkPlotPoints.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkVersion.h>
#include <vtkWindowToImageFilter.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "trident/deviation/plot_axes.hpp"
#include "trident/report_render/report_render.hpp"
#include "trident/virtual_display/virtual_display.hpp"

// Xlib last: its macros (None, Bool, Status) must not reach the VTK headers.
#include <X11/Xlib.h>

namespace trident::report_render {
namespace {

using deviation::TrialRecord;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
struct Rgb {
    double r, g, b;
};
constexpr Rgb kPlanned{0.84, 0.15, 0.16};
constexpr Rgb kActual{0.12, 0.37, 0.75};
constexpr Rgb kPoints{0.17, 0.63, 0.17};
constexpr Rgb kEntryBar{0.30, 0.47, 0.66};
constexpr Rgb kExitBar{0.96, 0.52, 0.09};
constexpr Rgb kAngleBar{0.33, 0.64, 0.29};
constexpr Rgb kText{0.13, 0.13, 0.13};

using deviation::niceStep;
std::string num(double v, int decimals) { return deviation::axisLabel(v, decimals); }

// The X connection VTK renders through (VTK does not own it); GLX is checked first because VTK 9.1
// aborts the process when it finds no GLX.
class XConnection {
public:
    explicit XConnection(const std::string& name) {
        if (!virtual_display::displayHasGlx(name))
            throw RenderError("X display " + name + " does not answer or has no GLX extension");
        display_ = XOpenDisplay(name.c_str());
        if (!display_) throw RenderError("cannot open X display " + name);
    }
    ~XConnection() { XCloseDisplay(display_); }
    XConnection(const XConnection&) = delete;
    XConnection& operator=(const XConnection&) = delete;
    void* get() const { return display_; }

private:
    Display* display_ = nullptr;
};

// VTK errors reported by the objects it observes (ErrorEvent), turned into a RenderError.
class ErrorLog {
public:
    ErrorLog() {
        callback_->SetClientData(this);
        callback_->SetCallback([](vtkObject*, unsigned long, void* self, void* message) {
            auto* log = static_cast<ErrorLog*>(self);
            if (log->first_.empty()) log->first_ = message ? static_cast<const char*>(message) : "VTK error";
        });
    }
    void watch(vtkObject* object) { object->AddObserver(vtkCommand::ErrorEvent, callback_); }
    void check(const std::string& what) const {
        if (!first_.empty()) throw RenderError(what + ": " + first_);
    }

private:
    vtkNew<vtkCallbackCommand> callback_;
    std::string first_;
};

vtkNew<vtkRenderWindow> makeWindow(void* display, int width, int height, ErrorLog& log) {
    vtkNew<vtkRenderWindow> win;
    log.watch(win);
    win->SetDisplayId(display);
    win->SetOffScreenRendering(1);
    win->SetMultiSamples(0);
    win->SetSize(width, height);
    return win;
}

std::string capture(vtkRenderWindow* win, ErrorLog& log, const std::string& what) {
    win->Render();
    log.check(what);
    vtkNew<vtkWindowToImageFilter> grab;
    log.watch(grab);
    grab->SetInput(win);
    grab->SetInputBufferTypeToRGB();
    grab->ReadFrontBufferOff();
    grab->Update();
    vtkNew<vtkPNGWriter> png;
    log.watch(png);
    png->SetInputConnection(grab->GetOutputPort());
    png->WriteToMemoryOn();
    png->Write();
    log.check(what);
    vtkUnsignedCharArray* bytes = png->GetResult();
    if (!bytes || bytes->GetNumberOfValues() == 0) throw RenderError(what + ": the PNG writer produced nothing");
    return std::string(reinterpret_cast<const char*>(bytes->GetPointer(0)),
                       static_cast<std::size_t>(bytes->GetNumberOfValues()));
}

void styleText(vtkTextProperty* p, int size, bool bold = false, Rgb c = kText) {
    p->SetFontSize(size);
    p->SetBold(bold);
    p->SetColor(c.r, c.g, c.b);
    p->SetFontFamilyToArial();
}

void styleAxis(vtkAxis* axis, const std::string& title) {
    axis->SetTitle(title);
    styleText(axis->GetTitleProperties(), 16, true);
    styleText(axis->GetLabelProperties(), 14);
}

vtkNew<vtkTable> xyTable(const std::vector<double>& x, const std::vector<double>& y, const char* y_name) {
    vtkNew<vtkTable> table;
    vtkNew<vtkDoubleArray> xs, ys;
    xs->SetName("x");
    ys->SetName(y_name);
    for (std::size_t i = 0; i < x.size(); ++i) {
        xs->InsertNextValue(x[i]);
        ys->InsertNextValue(y[i]);
    }
    table->AddColumn(xs);
    table->AddColumn(ys);
    return table;
}

void addLine(vtkChartXY* chart, const std::vector<double>& x, const std::vector<double>& y, Rgb c, float width,
             int line_type, const std::string& label) {
    const auto table = xyTable(x, y, label.empty() ? "line" : label.c_str());
    vtkPlot* line = chart->AddPlot(vtkChart::LINE);
    line->SetInputData(table, 0, 1);
    line->SetColor(c.r, c.g, c.b);
    line->SetWidth(width);
    line->GetPen()->SetLineType(line_type);
    if (label.empty()) line->SetLegendVisibility(false);
    else line->SetLabel(label);
}

// One panel of the bar figure: a bar per trial, the series' mean (dashed) and the paper's (dotted).
void barPanel(vtkContextScene* scene, const vtkRectf& rect, const std::string& title, const std::string& unit,
              const std::vector<std::string>& labels, const std::vector<double>& values, double paper_mean, Rgb colour,
              int decimals) {
    vtkNew<vtkChartXY> chart;
    chart->SetAutoSize(false);
    chart->SetSize(rect);
    chart->SetTitle(title);
    styleText(chart->GetTitleProperties(), 20, true);
    const std::size_t n = values.size();
    std::vector<double> x;
    double vmax = std::isfinite(paper_mean) ? paper_mean : 0.0, mean = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        x.push_back(static_cast<double>(i + 1));
        vmax = std::max(vmax, values[i]);
        mean += values[i];
    }
    mean /= static_cast<double>(std::max<std::size_t>(n, 1));
    const auto table = xyTable(x, values, title.c_str());
    auto* bar = vtkPlotBar::SafeDownCast(chart->AddPlot(vtkChart::BAR));
    bar->SetInputData(table, 0, 1);
    bar->SetColor(colour.r, colour.g, colour.b);
    bar->SetWidth(0.6f);
    bar->SetLabel("per trial");
    const double lo = 0.4, hi = static_cast<double>(n) + 0.6;
    addLine(chart, {lo, hi}, {mean, mean}, {0, 0, 0}, 2.5f, vtkPen::DASH_LINE, "series mean " + num(mean, decimals) + " " + unit);
    if (std::isfinite(paper_mean))
        addLine(chart, {lo, hi}, {paper_mean, paper_mean}, {0.45, 0.45, 0.45}, 2.5f, vtkPen::DOT_LINE,
                "paper mean " + num(paper_mean, decimals) + " " + unit);

    vtkAxis* bottom = chart->GetAxis(vtkAxis::BOTTOM);
    styleAxis(bottom, "Trial");
    bottom->SetBehavior(vtkAxis::FIXED);
    bottom->SetRange(lo, hi);
    bottom->SetGridVisible(false);
    vtkNew<vtkDoubleArray> ticks;
    vtkNew<vtkStringArray> tick_labels;
    const std::size_t every = std::max<std::size_t>(1, (n + 11) / 12);
    for (std::size_t i = 0; i < n; i += every) {
        ticks->InsertNextValue(x[i]);
        tick_labels->InsertNextValue(labels[i].size() > 8 ? labels[i].substr(0, 7) + "~" : labels[i]);
    }
    bottom->SetCustomTickPositions(ticks, tick_labels);
    vtkAxis* left = chart->GetAxis(vtkAxis::LEFT);
    styleAxis(left, title + " (" + unit + ")");
    left->SetBehavior(vtkAxis::FIXED);
    const double top = std::max(vmax, 1e-3) * 1.45;  // headroom for the legend
    left->SetRange(0.0, niceStep(top / 5.0) * std::ceil(top / niceStep(top / 5.0)));
    chart->SetShowLegend(true);
    chart->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
    chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
    chart->GetLegend()->SetLabelSize(13);
    scene->AddItem(chart);
}

std::string renderBars(const std::vector<TrialRecord>& trials, void* display) {
    ErrorLog log;
    auto win = makeWindow(display, kBarsFigure.width, kBarsFigure.height, log);
    vtkNew<vtkContextView> view;
    view->SetRenderWindow(win);
    view->GetRenderer()->SetBackground(1, 1, 1);
    const auto s = deviation::deviationSeries(trials);
    const auto paper = deviation::referenceRows().front();
    const float w = static_cast<float>(kBarsFigure.width) / 3.0f, h = static_cast<float>(kBarsFigure.height);
    barPanel(view->GetScene(), vtkRectf(0, 0, w, h), "Entry deviation", "mm", s.labels, s.entry_mm, paper.entry_mean,
             kEntryBar, 3);
    barPanel(view->GetScene(), vtkRectf(w, 0, w, h), "Exit deviation", "mm", s.labels, s.exit_mm, paper.exit_mean,
             kExitBar, 3);
    barPanel(view->GetScene(), vtkRectf(2 * w, 0, w, h), "Angle deviation", "degrees", s.labels, s.angle_deg,
             paper.angle_mean, kAngleBar, 2);
    return capture(win, log, "VTK bar charts");
}

std::string renderTarget(const std::vector<TrialRecord>& trials, void* display) {
    ErrorLog log;
    auto win = makeWindow(display, kTargetFigure.width, kTargetFigure.height, log);
    vtkNew<vtkContextView> view;
    view->SetRenderWindow(win);
    view->GetRenderer()->SetBackground(1, 1, 1);
    vtkNew<vtkChartXY> chart;
    // Equal scales: the axes are put on a square.
    chart->SetLayoutStrategy(vtkChart::AXES_TO_RECT);
    chart->SetSize(vtkRectf(90, 80, 480, 480));
    chart->SetTitle("Offsets across the planned axis");
    styleText(chart->GetTitleProperties(), 20, true);
    std::vector<double> ex, ey, ax, ay;
    double rmax = 0.0;
    for (const auto& t : trials) {
        const Vector3d u = (t.planned_apex - t.planned_entry).normalized();
        const Vector3d ref = std::abs(u.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
        const Vector3d e1 = (ref - ref.dot(u) * u).normalized();
        const Vector3d e2 = u.cross(e1);
        const Vector3d de = t.actual_entry - t.planned_entry, da = t.actual_apex - t.planned_apex;
        ex.push_back(de.dot(e1));
        ey.push_back(de.dot(e2));
        ax.push_back(da.dot(e1));
        ay.push_back(da.dot(e2));
        rmax = std::max({rmax, std::hypot(ex.back(), ey.back()), std::hypot(ax.back(), ay.back())});
    }
    const double extent = std::max(1.0, rmax * 1.15);
    bool first_ring = true;
    for (double ring : {0.5, 1.0, 2.0, 3.0, 5.0}) {
        if (ring > extent) break;
        std::vector<double> cx, cy;
        for (int i = 0; i <= 96; ++i) {
            cx.push_back(ring * std::cos(2 * kPi * i / 96));
            cy.push_back(ring * std::sin(2 * kPi * i / 96));
        }
        addLine(chart, cx, cy, {0.62, 0.62, 0.62}, 1.5f, vtkPen::SOLID_LINE,
                first_ring ? "rings 0.5 / 1 / 2 / 3 / 5 mm" : "");
        first_ring = false;
    }
    for (std::size_t i = 0; i < ex.size(); ++i)
        addLine(chart, {ex[i], ax[i]}, {ey[i], ay[i]}, {0.78, 0.78, 0.78}, 1.0f, vtkPen::SOLID_LINE, "");
    const auto points = [&](const std::vector<double>& x, const std::vector<double>& y, Rgb c, int marker,
                            const char* label) {
        const auto table = xyTable(x, y, label);
        auto* p = vtkPlotPoints::SafeDownCast(chart->AddPlot(vtkChart::POINTS));
        p->SetInputData(table, 0, 1);
        p->SetColor(c.r, c.g, c.b);
        p->SetMarkerStyle(marker);
        p->SetMarkerSize(11.0f);
        p->SetLabel(label);
    };
    points(ex, ey, kPlanned, vtkPlotPoints::CIRCLE, "entry offset");
    points(ax, ay, kActual, vtkPlotPoints::SQUARE, "apex offset");
    for (int a : {vtkAxis::BOTTOM, vtkAxis::LEFT}) {
        vtkAxis* axis = chart->GetAxis(a);
        styleAxis(axis, a == vtkAxis::BOTTOM ? "e1: image x (or y) across the plan (mm)" : "e2 = axis x e1 (mm)");
        axis->SetBehavior(vtkAxis::FIXED);
        axis->SetRange(-extent, extent);
    }
    chart->SetShowLegend(true);
    chart->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
    chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
    chart->GetLegend()->SetLabelSize(13);
    view->GetScene()->AddItem(chart);
    return capture(win, log, "VTK target plot");
}

vtkNew<vtkActor> actorOf(vtkAlgorithmOutput* port, Rgb c, double opacity = 1.0) {
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(port);
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(c.r, c.g, c.b);
    actor->GetProperty()->SetOpacity(opacity);
    return actor;
}

void addSphere(vtkRenderer* ren, const Vector3d& p, double radius, Rgb c) {
    vtkNew<vtkSphereSource> s;
    s->SetCenter(p.x(), p.y(), p.z());
    s->SetRadius(radius);
    s->SetThetaResolution(24);
    s->SetPhiResolution(16);
    ren->AddActor(actorOf(s->GetOutputPort(), c));
}

void addText(vtkRenderer* ren, const std::string& text, double x, double y, int size, Rgb c, bool bold = false) {
    vtkNew<vtkTextActor> t;
    t->SetInput(text.c_str());
    styleText(t->GetTextProperty(), size, bold, c);
    t->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    t->GetPositionCoordinate()->SetValue(x, y);
    ren->AddActor2D(t);
}

struct SceneView {
    std::string title, directions;
    Vector3d toward_viewer, up;
};

// One viewport of the snapshot: planned implants (translucent cylinders of the implant diameter, or a
// thin one when it is not known) with their axes, actual axes as tubes, measured points, a scale bar.
void snapshotView(vtkRenderWindow* win, const double viewport[4], const SceneView& v,
                  const std::vector<TrialRecord>& trials, const double bounds[6], double radius_default) {
    vtkNew<vtkRenderer> ren;
    ren->SetViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
    ren->SetUseDepthPeeling(1);  // the translucent implants
    ren->SetBackground(1, 1, 1);
    win->AddRenderer(ren);
    const auto labels = deviation::siteLabels(trials);
    for (std::size_t i = 0; i < trials.size(); ++i) {
        const auto& t = trials[i];
        const Vector3d axis = t.planned_apex - t.planned_entry;
        const double length = axis.norm();
        const Vector3d u = axis / length;
        const Vector3d ref = std::abs(u.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
        const Vector3d e1 = (ref - ref.dot(u) * u).normalized(), e2 = e1.cross(u);
        const double r = t.implant_diameter_mm > 0 ? t.implant_diameter_mm / 2 : radius_default;
        const Vector3d mid = (t.planned_entry + t.planned_apex) / 2;
        vtkNew<vtkCylinderSource> cyl;  // unit radius and height along y, centred at the origin
        cyl->SetRadius(1.0);
        cyl->SetHeight(1.0);
        cyl->SetResolution(48);
        auto implant = actorOf(cyl->GetOutputPort(), kPlanned, 0.28);
        vtkNew<vtkMatrix4x4> m;
        for (int i = 0; i < 3; ++i) {
            m->SetElement(i, 0, e1[i] * r);
            m->SetElement(i, 1, u[i] * length);
            m->SetElement(i, 2, e2[i] * r);
            m->SetElement(i, 3, mid[i]);
        }
        implant->SetUserMatrix(m);
        implant->GetProperty()->BackfaceCullingOn();
        ren->AddActor(implant);

        vtkNew<vtkLineSource> planned;
        planned->SetPoint1(t.planned_entry.data());
        planned->SetPoint2(t.planned_apex.data());
        auto planned_actor = actorOf(planned->GetOutputPort(), kPlanned);
        planned_actor->GetProperty()->SetLineWidth(3.0f);
        ren->AddActor(planned_actor);
        addSphere(ren, t.planned_entry, 0.22, kPlanned);

        vtkNew<vtkLineSource> actual;
        actual->SetPoint1(t.actual_entry.data());
        actual->SetPoint2(t.actual_apex.data());
        vtkNew<vtkTubeFilter> tube;
        tube->SetInputConnection(actual->GetOutputPort());
        tube->SetRadius(0.12);
        tube->SetNumberOfSides(16);
        tube->CappingOn();
        ren->AddActor(actorOf(tube->GetOutputPort(), kActual));
        addSphere(ren, t.actual_entry, 0.2, kActual);

        if (!t.points.empty()) {
            vtkNew<vtkPoints> pts;
            vtkNew<vtkCellArray> verts;
            for (const auto& p : t.points) {
                const vtkIdType id = pts->InsertNextPoint(p.data());
                verts->InsertNextCell(1, &id);
            }
            vtkNew<vtkPolyData> poly;
            poly->SetPoints(pts);
            poly->SetVerts(verts);
            vtkNew<vtkPolyDataMapper> mapper;
            mapper->SetInputData(poly);
            vtkNew<vtkActor> cloud;
            cloud->SetMapper(mapper);
            cloud->GetProperty()->SetColor(kPoints.r, kPoints.g, kPoints.b);
            cloud->GetProperty()->SetPointSize(6.0f);
            cloud->GetProperty()->RenderPointsAsSpheresOn();
            ren->AddActor(cloud);
        }
        if (labels[i].empty()) continue;
        vtkNew<vtkBillboardTextActor3D> label;
        label->SetInput(labels[i].c_str());
        const Vector3d at = t.planned_entry - u * 1.0 + e1 * (r + 0.6);  // beside the implant: seen along its axis too
        label->SetPosition(at.x(), at.y(), at.z());
        styleText(label->GetTextProperty(), 14, true);
        ren->AddActor(label);
    }
    // Parallel projection fitted to the scene's bounds in this view's plane.
    const Vector3d centre((bounds[0] + bounds[1]) / 2, (bounds[2] + bounds[3]) / 2, (bounds[4] + bounds[5]) / 2);
    const Vector3d right = v.up.cross(v.toward_viewer).normalized();
    double half_w = 0, half_h = 0;
    for (int c = 0; c < 8; ++c) {
        const Vector3d corner(bounds[c & 1], bounds[2 + ((c >> 1) & 1)], bounds[4 + ((c >> 2) & 1)]);
        half_w = std::max(half_w, std::abs((corner - centre).dot(right)));
        half_h = std::max(half_h, std::abs((corner - centre).dot(v.up)));
    }
    const int* size = win->GetSize();
    const double aspect = (viewport[2] - viewport[0]) * size[0] / ((viewport[3] - viewport[1]) * size[1]);
    const double scale = std::max(half_h, half_w / aspect) * 1.3;  // half the view's height, mm
    vtkCamera* cam = ren->GetActiveCamera();
    const Vector3d eye = centre + v.toward_viewer * 500.0;
    cam->SetFocalPoint(centre.data());
    cam->SetPosition(eye.data());
    cam->SetViewUp(v.up.data());
    cam->ParallelProjectionOn();
    cam->SetParallelScale(scale);
    ren->ResetCameraClippingRange(const_cast<double*>(bounds));

    // Scale bar in the view plane (exact in a parallel projection), bottom left.
    const double bar = niceStep(scale * aspect * 2 / 5);
    const Vector3d start = centre - right * (scale * aspect * 0.85) - v.up * (scale * 0.78);
    const Vector3d end = start + right * bar;
    vtkNew<vtkLineSource> bar_line;
    bar_line->SetPoint1(start.data());
    bar_line->SetPoint2(end.data());
    auto bar_actor = actorOf(bar_line->GetOutputPort(), {0, 0, 0});
    bar_actor->GetProperty()->SetLineWidth(4.0f);
    bar_actor->GetProperty()->LightingOff();
    ren->AddActor(bar_actor);
    vtkNew<vtkBillboardTextActor3D> bar_label;
    bar_label->SetInput((num(bar, bar >= 1 ? 0 : 1) + " mm").c_str());
    const Vector3d at = start + right * (bar / 2) + v.up * (scale * 0.05);
    bar_label->SetPosition(at.x(), at.y(), at.z());
    styleText(bar_label->GetTextProperty(), 15, true);
    bar_label->GetTextProperty()->SetJustificationToCentered();
    ren->AddActor(bar_label);
    addText(ren, v.directions, 0.03, 0.02, 14, {0.35, 0.35, 0.35});
    addText(ren, v.title, 0.03, 0.93, 17, kText, true);
}

std::string renderSnapshot(const std::vector<TrialRecord>& trials, void* display) {
    ErrorLog log;
    auto win = makeWindow(display, kSnapshotFigure.width, kSnapshotFigure.height, log);
    win->SetAlphaBitPlanes(1);
    // The scene's bounds, padded by the largest implant radius (and at least 1 mm).
    double b[6] = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    double pad = 1.0;
    const auto grow = [&](const Vector3d& p) {
        for (int i = 0; i < 3; ++i) {
            b[2 * i] = std::min(b[2 * i], p[i]);
            b[2 * i + 1] = std::max(b[2 * i + 1], p[i]);
        }
    };
    for (const auto& t : trials) {
        grow(t.planned_entry);
        grow(t.planned_apex);
        grow(t.actual_entry);
        grow(t.actual_apex);
        for (const auto& p : t.points) grow(p);
        pad = std::max(pad, t.implant_diameter_mm / 2 + 0.5);
    }
    for (int i = 0; i < 3; ++i) {
        b[2 * i] -= pad;
        b[2 * i + 1] += pad;
    }
    // Oblique: azimuth 45, elevation 30, from the patient's left, anterior and above (LPS), superior up.
    const double az = 45.0 * kPi / 180.0, el = 30.0 * kPi / 180.0;
    const Vector3d oblique(std::cos(el) * std::sin(az), -std::cos(el) * std::cos(az), std::sin(el));
    const std::vector<SceneView> views = {
        {"Oblique (azimuth 45, elevation 30)", "from left-anterior-superior; up: +z (S)", oblique, Vector3d::UnitZ()},
        {"Axial-like (x-y), from below", "right: +x (L), up: -y (A)", -Vector3d::UnitZ(), -Vector3d::UnitY()},
        {"Sagittal-like (y-z), from the left", "right: +y (P), up: +z (S)", Vector3d::UnitX(), Vector3d::UnitZ()},
    };
    const double ports[3][4] = {{0.0, 0.09, 0.4, 1.0}, {0.4, 0.09, 0.7, 1.0}, {0.7, 0.09, 1.0, 1.0}};
    bool any_unknown = false;
    for (const auto& t : trials) any_unknown = any_unknown || !(t.implant_diameter_mm > 0);
    for (std::size_t i = 0; i < views.size(); ++i) snapshotView(win, ports[i], views[i], trials, b, 0.35);
    // Legend: a strip under the three views.
    vtkNew<vtkRenderer> legend;
    legend->SetViewport(0.0, 0.0, 1.0, 0.09);
    legend->SetBackground(1, 1, 1);
    win->AddRenderer(legend);
    addText(legend, std::string("red: planned implant (cylinder") + (any_unknown ? ", thin where the diameter is unknown" : "") +
                        ") and axis, entry dot", 0.01, 0.3, 15, kPlanned, true);
    addText(legend, "blue: actual axis, entry dot", 0.45, 0.3, 15, kActual, true);
    addText(legend, "green: measured points", 0.62, 0.3, 15, kPoints, true);
    addText(legend, "image frame, LPS, mm", 0.82, 0.3, 15, kText, false);
    return capture(win, log, "VTK 3D snapshot");
}

}  // namespace

bool builtWithVtk() { return true; }

std::vector<deviation::PngFigure> renderVtkFigures(const std::vector<TrialRecord>& trials, const std::string& display) {
    if (trials.empty()) throw RenderError("no trials to plot");
    const XConnection x(display);
    const std::string vtk = std::string("VTK ") + vtkVersion::GetVTKVersion();
    std::vector<deviation::PngFigure> out;
    out.push_back({kBarsFigure.file,
                   "Per-trial deviations (" + vtk + " charts): entry and exit in mm, angle in degrees; dashed black: "
                   "this series' mean, dotted grey: the paper's mean (Table 1).",
                   renderBars(trials, x.get())});
    out.push_back({kSnapshotFigure.file,
                   "Plan vs actual (" + vtk + " 3D snapshot): planned implants as red cylinders with their axes, actual "
                   "axes in blue, measured points in green, in the image frame (LPS, mm). Parallel projections; the "
                   "scale bar holds in each view's plane.",
                   renderSnapshot(trials, x.get())});
    out.push_back({kTargetFigure.file,
                   "Entry (red circles) and apex (blue squares) offsets across the planned axis, each trial in its "
                   "plan's frame (" + vtk + " chart).",
                   renderTarget(trials, x.get())});
    return out;
}

}  // namespace trident::report_render
