#include "trident/registration/layout.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>

#include "trident/config/json_reader.hpp"
#include "trident/registration/paired.hpp"
#include "trident/registration/refusal.hpp"

namespace trident::registration {
namespace {

double lineSpread(const std::vector<Eigen::Vector3d>& points) {
    Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(points.size()));
    for (std::size_t i = 0; i < points.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = points[i];
    const Eigen::Matrix3Xd c = m.colwise() - m.rowwise().mean();
    return Eigen::JacobiSVD<Eigen::Matrix3Xd>(c).singularValues()(1) / std::sqrt(static_cast<double>(points.size()));
}

}  // namespace

FiducialLayout loadFiducialLayout(const std::filesystem::path& file) {
    const auto json = config::readJsonFile(file);
    const config::JsonReader root(json, file.string());
    root.expectObject({"name", "bead_diameter_mm", "beads_mm"});
    FiducialLayout layout;
    layout.name = root.requiredString("name");
    layout.bead_diameter_mm = root.requiredNumber("bead_diameter_mm", 0.05, 20.0);
    for (const auto& b : root.array("beads_mm")) layout.beads_mm.push_back(b.asVector3());
    if (layout.beads_mm.size() < 3) {
        root.fail("beads_mm", "expected at least 3 beads, found " + std::to_string(layout.beads_mm.size()));
    }
    if (lineSpread(layout.beads_mm) < 1.0) {
        root.fail("beads_mm", "the beads are collinear (RMS distance from their common line " +
                                  formatNumber(lineSpread(layout.beads_mm)) + " mm); a layout needs a 2D or 3D spread");
    }
    return layout;
}

OrderedBeads orderBeads(const std::vector<DetectedBead>& beads, const FiducialLayout& layout) {
    if (layout.beads_mm.size() < 3) {
        throw RegistrationRefused(RefusalReason::TOO_FEW_POINTS,
                                  "layout '" + layout.name + "' has " + std::to_string(layout.beads_mm.size()) +
                                      " beads; at least 3 are needed");
    }
    if (beads.size() < layout.beads_mm.size()) {
        throw RegistrationRefused(RefusalReason::NO_CORRESPONDENCE,
                                  std::to_string(beads.size()) + " beads detected, but layout '" + layout.name +
                                      "' has " + std::to_string(layout.beads_mm.size()));
    }
    std::vector<Eigen::Vector3d> detected;
    for (const auto& b : beads) detected.push_back(b.center_mm);
    const double gate = std::max(1.0, 0.5 * layout.bead_diameter_mm);
    const auto c = findCorrespondence(layout.beads_mm, detected, gate, 0.5 * gate);
    const int n = static_cast<int>(layout.beads_mm.size());
    if (c.matched < n) {
        std::string missing;
        for (int i = 0; i < n; ++i) {
            if (c.moving_index[static_cast<std::size_t>(i)] < 0) {
                missing += (missing.empty() ? "" : ", ") + std::to_string(i + 1) + " " + formatPoint(layout.beads_mm[static_cast<std::size_t>(i)]);
            }
        }
        throw RegistrationRefused(RefusalReason::NO_CORRESPONDENCE,
                                  "cannot order the detected beads against layout '" + layout.name + "': " +
                                      (c.matched < 3 ? "no 3 detected beads match its distances within " + formatNumber(gate) + " mm"
                                                     : "no detected bead for layout bead(s) " + missing + " within " +
                                                           formatNumber(gate) + " mm"));
    }
    if (c.ambiguous) {
        throw RegistrationRefused(RefusalReason::AMBIGUOUS,
                                  "the order of the beads is ambiguous against layout '" + layout.name +
                                      "': two orderings fit with RMS " + formatNumber(c.rms_mm) + " and " +
                                      formatNumber(c.second_rms_mm) + " mm (is the layout symmetric?)");
    }
    OrderedBeads out;
    out.detected_index = c.moving_index;
    out.fit_rms_mm = c.rms_mm;
    std::vector<bool> used(beads.size(), false);
    for (int m : c.moving_index) {
        out.centers_mm.push_back(detected[static_cast<std::size_t>(m)]);
        used[static_cast<std::size_t>(m)] = true;
    }
    for (std::size_t j = 0; j < beads.size(); ++j) {
        if (!used[j]) out.warnings.push_back("detected bead " + std::to_string(j + 1) + " at " + formatPoint(detected[j]) +
                                             " mm matches no bead of layout '" + layout.name + "'");
    }
    if (c.rms_mm > 0.5 * gate) {
        out.warnings.push_back("the layout fits the beads with RMS " + formatNumber(c.rms_mm) +
                               " mm: check the tube definition");
    }
    return out;
}

}  // namespace trident::registration
