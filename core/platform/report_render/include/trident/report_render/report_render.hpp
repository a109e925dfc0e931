#pragma once
// The deviation report's plots rendered with VTK 9 off-screen to PNG: per-trial bar charts of entry, exit
// and angle deviation (vtkChartXY), a 3D snapshot of plan vs actual (planned implant cylinders and axes,
// actual axes, measured points, mm axes) and the target plot of the offsets across each planned axis.
// VTK 9.1 on Debian renders through GLX only, so rendering needs an X server: the current DISPLAY when it
// answers, else a private Xvfb (trident::virtual_display). When that is impossible the report keeps
// core/patient/deviation's inline SVG plots and says why (ReportPlots::reason).
#include <string>
#include <vector>

#include "trident/deviation/report.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::report_render {

// auto: VTK when it can render, else SVG (stated); vtk: VTK or an error; svg: the SVG plots.
enum class PlotMode { Auto, Vtk, Svg };
// "auto", "vtk" or "svg"; anything else is a trident::ConfigError at `where`.
PlotMode parsePlotMode(const std::string& text, const std::string& where);
const char* plotModeName(PlotMode mode);

// VTK could not render (no display, no GLX, a VTK error, or built without VTK).
class RenderError : public Error {
public:
    using Error::Error;
};

// The figures' file names and pixel sizes.
struct FigureSpec {
    const char* file;
    int width, height;
};
inline constexpr FigureSpec kBarsFigure{"plot_deviations.png", 1500, 500};
inline constexpr FigureSpec kSnapshotFigure{"plot_plan_vs_actual.png", 1500, 560};
inline constexpr FigureSpec kTargetFigure{"plot_target.png", 760, 640};

struct RenderOptions {
    PlotMode mode = PlotMode::Auto;
    bool force_xvfb = false;             // render on a private Xvfb even when DISPLAY answers
    std::string xvfb_program = "Xvfb";   // searched on PATH
};

bool builtWithVtk();

// The three figures (bars, snapshot, target, in that order), rendered on `display` (an X display name
// that answers). Throws RenderError.
std::vector<deviation::PngFigure> renderVtkFigures(const std::vector<deviation::TrialRecord>& trials,
                                                   const std::string& display);

// The plots for writeReport: the VTK figures (on DISPLAY, or a private Xvfb started and stopped here) or
// the SVG plots, with the reason. Mode vtk throws RenderError (or virtual_display's error, a
// trident::Error) when VTK cannot render; auto then falls back to SVG.
deviation::ReportPlots renderPlots(const std::vector<deviation::TrialRecord>& trials,
                                   const RenderOptions& options = {});

}  // namespace trident::report_render
