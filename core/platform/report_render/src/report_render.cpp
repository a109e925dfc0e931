// Choosing the report's plot renderer: VTK on an X display (DISPLAY or a private Xvfb), else SVG.
#include "trident/report_render/report_render.hpp"

#ifdef TRIDENT_REPORT_RENDER_VTK
#include "trident/virtual_display/virtual_display.hpp"
#endif

namespace trident::report_render {

PlotMode parsePlotMode(const std::string& text, const std::string& where) {
    if (text == "auto") return PlotMode::Auto;
    if (text == "vtk") return PlotMode::Vtk;
    if (text == "svg") return PlotMode::Svg;
    throw ConfigError(where, "expected \"auto\", \"vtk\" or \"svg\", got \"" + text + "\"");
}

const char* plotModeName(PlotMode mode) {
    switch (mode) {
        case PlotMode::Vtk: return "vtk";
        case PlotMode::Svg: return "svg";
        case PlotMode::Auto: break;
    }
    return "auto";
}

#ifndef TRIDENT_REPORT_RENDER_VTK
bool builtWithVtk() { return false; }

std::vector<deviation::PngFigure> renderVtkFigures(const std::vector<deviation::TrialRecord>&, const std::string&) {
    throw RenderError("this build of Trident has no VTK renderer (VTK 9 or Xlib was not found at configure time)");
}
#endif

deviation::ReportPlots renderPlots(const std::vector<deviation::TrialRecord>& trials, const RenderOptions& options) {
    deviation::ReportPlots plots;
    if (options.mode == PlotMode::Svg) {
        plots.reason = "SVG plots requested (plots = svg)";
        return plots;
    }
    try {
#ifdef TRIDENT_REPORT_RENDER_VTK
        virtual_display::VirtualDisplayOptions vo;
        vo.program = options.xvfb_program;
        vo.force = options.force_xvfb;
        const virtual_display::VirtualDisplay display(vo);
        plots.figures = renderVtkFigures(trials, display.name());
        plots.renderer = "vtk";
        plots.reason = "VTK charts rendered off-screen " +
                       (display.started() ? "on a private Xvfb (" +
                                                std::string(options.force_xvfb ? "forced" : "no usable DISPLAY") + ")"
                                          : "on DISPLAY " + display.name());
#else
        plots.figures = renderVtkFigures(trials, "");
#endif
    } catch (const Error& e) {
        if (options.mode == PlotMode::Vtk) throw RenderError(std::string("VTK plots (plots = vtk) failed: ") + e.what());
        plots = {};
        plots.reason = std::string("fallback to SVG: VTK rendering unavailable: ") + e.what();
    }
    return plots;
}

}  // namespace trident::report_render
