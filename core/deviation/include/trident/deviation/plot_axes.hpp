#pragma once
// Axis helpers shared by the report's plot renderers (SVG here, VTK in core/report_render).
#include <string>

namespace trident::deviation {

// A "nice" axis step (1, 2 or 5 times a power of ten) near `raw`.
double niceStep(double raw);

// `v` with `decimals` fixed decimals, for axis labels.
std::string axisLabel(double v, int decimals = 1);

}  // namespace trident::deviation
