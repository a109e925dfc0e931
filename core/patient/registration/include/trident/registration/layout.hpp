#pragma once
// The locating tube's geometry definition and the ordering of detected beads against it.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "trident/registration/beads.hpp"

namespace trident::registration {

struct FiducialLayout {
    std::string name;
    double bead_diameter_mm = 1.5;
    std::vector<Eigen::Vector3d> beads_mm;  // tube frame
};

// {"name": "...", "bead_diameter_mm": 1.5, "beads_mm": [[x, y, z], ...]} (at least 3 beads, not
// collinear). Errors are ConfigErrors naming the file and JSON field.
FiducialLayout loadFiducialLayout(const std::filesystem::path& file);

struct OrderedBeads {
    std::vector<Eigen::Vector3d> centers_mm;  // layout order, image frame
    std::vector<int> detected_index;          // index into the detected beads, per layout bead
    double fit_rms_mm = 0.0;                  // rigid fit of the layout onto the ordered beads
    std::vector<std::string> warnings;        // e.g. detected beads that match no layout bead
};

// Pairs every layout bead with a detected bead by rigid-invariant matching (the pairwise distances,
// see findCorrespondence in paired.hpp) with a gate of max(1 mm, half the bead diameter). Extra
// detected beads are allowed (warned about). Throws RegistrationRefused (a ConfigError) when a
// layout bead has no match (NO_CORRESPONDENCE, naming it), when the layout's symmetry makes the
// order ambiguous (AMBIGUOUS), or on too few / collinear layout beads.
OrderedBeads orderBeads(const std::vector<DetectedBead>& beads, const FiducialLayout& layout);

}  // namespace trident::registration
