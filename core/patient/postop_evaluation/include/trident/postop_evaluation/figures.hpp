#pragma once
// Pictures of a post-operative evaluation a clinician reads at a glance (PNG, OpenCV):
// - along_axis_1.png, along_axis_2.png: two orthogonal planes containing the planned axis;
// - across_axis.png: the plane across the planned axis at half its depth;
// - checkerboard.png: pre-op and registered post-op in alternating squares, in the first plane.
// In the fused pictures the pre-op scan is grey and the post-op scan, resampled into the pre-op frame
// with the registration, is added in red (metal is bright red; misregistered edges show as red/grey
// fringes). The planned implant outline is drawn in green, the actual one in yellow, with a legend.
#include <filesystem>
#include <string>
#include <vector>

#include "trident/postop_evaluation/evaluate.hpp"
#include "trident/sdk/planner.hpp"

namespace trident::postop_evaluation {

struct FigureOptions {
    double half_width_mm = 14.0;   // each picture shows +- this around the implant
    double pixel_mm = 0.08;
    double window_low_hu = -600.0, window_high_hu = 2600.0;
    double checker_mm = 4.0;
};

// Writes the pictures into `dir` (created if needed); returns their file names (not paths), in the
// order above. `plan` gives the implant's diameter for the outlines. Throws ConfigError when a file
// cannot be written.
std::vector<std::string> writeFigures(const Volume& preop, const Volume& postop, const ImplantPlan& plan,
                                      const Evaluation& evaluation, const std::filesystem::path& dir,
                                      const FigureOptions& options = {});

}  // namespace trident::postop_evaluation
