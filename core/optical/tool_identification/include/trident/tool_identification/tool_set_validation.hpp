#pragma once
// Static check of a set of tool (marker template) definitions before tracking with them: can the
// identifier tell each tool's markers apart, and each tool from the others, from inter-marker
// distances alone?
//
// The rule. Identification prunes with |d_measured - d_model| <= tolerance, so two model
// distances closer than 2 x tolerance can both accept the same measurement. A relabelling is a
// map from k markers of a tool onto k distinct markers (of the same tool, not the identity, or of
// another tool) that keeps every one of the k(k-1)/2 distances within the separability margin
//     margin = 2 x tolerance + safety_margin_mm  (safety default 0.5 mm).
// k is the number of markers identification works from: all of them for a 3-marker tool, and
// n - 1 for a tool of n >= 4 markers (one may be hidden, PARTIALLY_VISIBLE).
//   * A relabelling of ALL markers of a tool onto itself: the tool is (nearly) symmetric, the
//     correspondence and so the pose is ambiguous -> refused. For 3 markers this is exactly "two
//     distances closer than the margin" (isosceles / equilateral).
//   * A relabelling of n - 1 markers of an n >= 4 tool onto itself: ambiguous only while one
//     marker is hidden -> a warning (refused with refuse_partial_ambiguity). The identifier still
//     reports AMBIGUOUS at run time when both labellings fit comparably.
//   * k_B markers of tool A matching k_B markers of tool B (e.g. a sub-triangle of A equal to B's
//     triangle): A's markers could be identified as B -> refused, both tools named.
// Also refused: fewer than 3 markers, non-finite values, markers closer than
// min_marker_separation_mm, (nearly) collinear markers, empty or duplicate names, max_fre_mm not
// positive, a zero axis. Warnings also list pairs of distances of one tool closer than twice the
// margin (informational: the design is near the limit, e.g. the reference's 71.00 / 72.03 mm).
#include <cstddef>
#include <string>
#include <vector>

#include "trident/sdk/tool.hpp"

namespace trident::tool_identification {

struct ValidationOptions {
    double safety_margin_mm = 0.5;          // added to 2 x tolerance
    double min_marker_separation_mm = 5.0;  // markers closer than this (or the margin) are refused
    bool allow_partial = true;              // tools with >= 4 markers may be identified with one hidden
    bool refuse_partial_ambiguity = false;  // n-1 marker self-relabellings refuse instead of warn
    std::size_t max_markers = 16;           // larger definitions are refused (search bound)
};

enum class IssueKind {
    INVALID_DEFINITION,  // malformed: too few markers, non-finite, collinear, duplicate name, ...
    SYMMETRIC,           // all markers of a tool can be relabelled
    PARTIAL_SYMMETRY,    // n - 1 markers of a tool can be relabelled (one hidden)
    CROSS_TOOL,          // markers of one tool can be identified as another tool
    CLOSE_DISTANCES,     // two distances of one tool closer than the margin (warning only)
};

struct ValidationIssue {
    IssueKind kind = IssueKind::INVALID_DEFINITION;
    std::string tool;
    std::string other_tool;  // CROSS_TOOL only
    std::string message;     // names the tool(s), the marker indices and the distances
};

struct ToolSetValidation {
    bool ok = true;                        // no reasons
    double separability_margin_mm = 0.0;   // the margin used
    std::vector<ValidationIssue> reasons;  // refusals
    std::vector<ValidationIssue> warnings;
    std::vector<std::string> refused_tools;  // names of the tools with at least one reason

    std::vector<std::string> reasonMessages() const;
};

double separabilityMargin(double tolerance_mm, const ValidationOptions& options = {});

ToolSetValidation validateToolSet(const std::vector<ToolDefinition>& tools, double tolerance_mm,
                                  const ValidationOptions& options = {});

}  // namespace trident::tool_identification
