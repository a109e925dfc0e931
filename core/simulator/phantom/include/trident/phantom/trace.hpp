#pragma once
// Held-out truth for trace registration: points a pointer would trace on the phantom's teeth,
// sampled on the analytic crowns that generateJawPhantom renders (phantom.cpp), not on any surface
// extracted from the volume, so that it can check that extraction.
//
// The crown of a tooth (PhantomTruth::teeth) is the solid of revolution about the apex -> crown
// axis that phantom.cpp paints as enamel: radius r (Tooth::radius_mm) up to 0.8 mm below the
// occlusal end, a bevel narrowing to 0.75 r at the occlusal end, and a flat occlusal disc there.
// Sampled, uniformly by area on each face:
// - occlusal: the flat disc (35 % of a tooth's points) and the bevel (15 %);
// - buccal: the cylinder over +-70 degrees about the buccal direction (away from the arch's inside),
//   from 1 mm above the crest to the bevel (50 %).
// `flat` samples the flat occlusal disc only, inside 60 % of its radius (away from the rim): one
// plane for all the chosen teeth (a degenerate trace). Each point gets Gaussian noise of noise_mm per axis; a fraction of outliers is lifted off
// the surface along its normal by 1.5 .. 5 mm (the pointer lifted). The points are then expressed
// in the reference frame: p_reference = reference_to_image^-1 * p_image.
// Landmarks: the centre of the occlusal disc ("cusp tip") of each landmark tooth, exact in the
// image and with landmark_noise_mm per axis in the reference frame.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "trident/phantom/phantom.hpp"

namespace trident::phantom {

struct TraceSimulationOptions {
    std::vector<int> teeth = {47, 45, 44, 43};  // FDI; each must be present in the phantom
    int points_per_tooth = 150;
    double noise_mm = 0.1;            // per axis, standard deviation
    double outlier_fraction = 0.0;    // of the points, lifted off (0 .. 0.5)
    bool flat = false;                // the flat occlusal disc only
    std::vector<int> landmark_teeth = {47, 43, 33};
    double landmark_noise_mm = 0.5;   // per axis, standard deviation (tracker side)
    std::uint64_t seed = 1;
    Eigen::Isometry3d reference_to_image = Eigen::Isometry3d::Identity();  // the registration's truth
};

struct SimulatedTrace {
    std::vector<Eigen::Vector3d> points_reference;  // what the pointer recorded (reference frame)
    std::vector<Eigen::Vector3d> surface_image;     // the true surface point of each (image frame)
    std::vector<Eigen::Vector3d> normal_image;      // its outward unit normal (image frame)
    std::vector<int> tooth_fdi;                     // per point
    std::vector<bool> outlier;                      // per point
    std::vector<Eigen::Vector3d> landmarks_image;      // exact
    std::vector<Eigen::Vector3d> landmarks_reference;  // touched, with noise
    Eigen::Isometry3d reference_to_image = Eigen::Isometry3d::Identity();
};

// Throws ConfigError("trace simulation: <field>") for an absent tooth or options out of range.
SimulatedTrace simulateTrace(const PhantomTruth& truth, const TraceSimulationOptions& options = {});

// A random rigid pose (uniform rotation, translation up to max_translation_mm in each axis) for a seed.
Eigen::Isometry3d randomPose(std::uint64_t seed, double max_translation_mm = 100.0);

}  // namespace trident::phantom
