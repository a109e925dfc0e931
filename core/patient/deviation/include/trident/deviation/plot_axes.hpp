#pragma once
// Axis and label helpers shared by the report's plot renderers (SVG here, VTK in core/platform/report_render).
#include <string>
#include <vector>

#include "trident/deviation/report.hpp"

namespace trident::deviation {

// A "nice" axis step (1, 2 or 5 times a power of ten) near `raw`.
double niceStep(double raw);

// `v` with `decimals` fixed decimals, for axis labels.
std::string axisLabel(double v, int decimals = 1);

// The bar charts' series: each trial's label and its entry / exit / angle deviation.
struct DeviationSeries {
    std::vector<std::string> labels;
    std::vector<double> entry_mm, exit_mm, angle_deg;
};
DeviationSeries deviationSeries(const std::vector<TrialRecord>& trials);

// One label per planned site: trials planned within 1 mm of one another's entry share the label of
// the first ("trial 1, trial 2", or "trial 1 ... trial 10 (10 trials)" beyond three); the other
// trials of the site get an empty one.
std::vector<std::string> siteLabels(const std::vector<TrialRecord>& trials);

}  // namespace trident::deviation
