#pragma once
// Making and checking an implant plan in the image frame (BRIEF section 2, step 5).
//
// The implant is a cylinder of the implant diameter from the entry (platform centre) to the apex.
// checkPlan fills the plan's findings, each named:
//   series            the plan is bound to the volume's series (a plan of another series is refused)
//   implant_length    |apex - entry| against the catalogue length (warning over 0.1 mm)
//   nerve_distance    implant surface to nerve canal surface, mm (warning under nerve_mm, error < 0)
//   tooth_distance    one per neighbouring tooth (FDI in the message), mm (warning under tooth_mm)
//   implant_distance  one per neighbouring implant, mm (warning under implant_mm)
//   bone_coverage     fraction of samples on the implant surface and on a 0.5 mm shell around it
//                     with HU >= bone_hu (warning under min_bone_coverage); the message also gives the
//                     minimum bone thickness
//   bone_thickness    minimum bone thickness around the lateral wall, mm (warning under
//                     min_bone_thickness_mm)
//   apex_in_bone      bone beyond the apex along the axis, mm (error when the apex is not in bone)
#include <Eigen/Core>
#include <limits>

#include "trident/planning/anatomy.hpp"
#include "trident/planning/geometry.hpp"
#include "trident/planning/implant_library.hpp"
#include "trident/sdk/planner.hpp"
#include "trident/sdk/volume.hpp"

namespace trident::planning {

struct SafetyMargins {
    double nerve_mm = 2.0;
    double tooth_mm = 1.5;
    double implant_mm = 3.0;
    double bone_hu = 300;
    double min_bone_coverage = 0.9;
    double min_bone_thickness_mm = 1.0;
};

// Optional keys nerve_mm, tooth_mm, implant_mm, bone_hu, min_bone_coverage, min_bone_thickness_mm.
SafetyMargins readMargins(const config::JsonReader& node);
nlohmann::json marginsToJson(const SafetyMargins& margins);

// Teeth and implants whose surface is within this distance are neighbours; the nearest one is
// always reported.
inline constexpr double kNeighbourRangeMm = 5.0;
// Tolerance between |apex - entry| and the catalogue length.
inline constexpr double kLengthToleranceMm = 0.1;
// The shell around the implant sampled for bone coverage.
inline constexpr double kCoverageShellMm = 0.5;

// A plan bound to the volume's series: the apex is placed along entry -> apex at the catalogue
// length. Throws ConfigError when entry and apex coincide or lie outside the volume.
trident::ImplantPlan makePlan(const trident::Volume& volume, const ImplantLibraryEntry& implant,
                              Eigen::Vector3d entry, Eigen::Vector3d apex);

// Throws ConfigError naming both UIDs when the plan belongs to another series.
void requireSameSeries(const trident::ImplantPlan& plan, const trident::Volume& volume);

// Runs every check and replaces the plan's findings. Throws ConfigError for a plan of another
// series, a degenerate implant, or entry/apex outside the volume.
trident::ImplantPlan checkPlan(const trident::Volume& volume, trident::ImplantPlan plan, const Anatomy& anatomy,
                               const SafetyMargins& margins = {});

Cylinder implantCylinder(const trident::ImplantPlan& plan);

// Implant surface to canal surface, mm (negative = intrusion); +infinity when no canal is traced.
double nerveDistanceMm(const trident::ImplantPlan& plan, const Anatomy& anatomy);
// Implant surface to the tooth (tube around crown-apex), mm.
double toothDistanceMm(const trident::ImplantPlan& plan, const Anatomy::Tooth& tooth);
// Implant surface to the other implant (tube of its radius around its axis), mm.
double implantDistanceMm(const trident::ImplantPlan& plan, const trident::ImplantPlan& other);

struct BoneCoverage {
    double fraction = 0.0;           // samples with HU >= bone_hu / all samples
    int samples = 0;                 // surface + shell samples (outside the volume: not bone)
    double min_thickness_mm = 0.0;   // over radial rays from the lateral wall (0 where the wall is not in bone)
    double min_thickness_depth_mm = 0.0;  // where: distance below the platform
    double apex_hu = 0.0;            // trilinear HU at the apex (-1000 outside the volume)
    double bone_beyond_apex_mm = 0.0;     // along the axis from the apex until HU < bone_hu
};
// Sample step h = min spacing clamped to [0.1, 0.5] mm; thickness rays reach at most 10 mm.
BoneCoverage boneCoverage(const trident::Volume& volume, const trident::ImplantPlan& plan, double bone_hu);

// The finding called `name`, or nullptr (the first one when there are several).
const trident::Finding* findFinding(const trident::ImplantPlan& plan, const std::string& name);
// "error" > "warning" > "info"; "info" for a plan without findings.
std::string worstSeverity(const trident::ImplantPlan& plan);

}  // namespace trident::planning
