#pragma once
// Fiducial bead detection in a CT/CBCT volume (the locating tube's "developing points", §2.2).
//
// 1. Threshold: voxels >= threshold_hu; 26-connected components.
// 2. Per component, a local refinement in a box around it: background b = median of a shell of
//    voxels around the component (noise sigma_n = 1.4826 * MAD of that shell); then the
//    intensity-weighted centroid c = sum w_i x_i / sum w_i with w_i = I_i - b over the voxels
//    within r + 2.5 voxels of the current centre (r = the thresholded blob's equivalent radius,
//    at least the nominal bead radius) that are not part of another bright blob, iterated 4 times.
//    Partial-volume voxels below the threshold therefore count with their fraction, which makes the
//    centroid sub-voxel (the tests measure < 0.05 mm at 0.2 mm voxels).
// 3. Size: volume = voxels of the refinement region at or above half the bead's contrast
//    (b + (peak - b) / 2, the half-maximum surface, independent of the contrast), times the
//    voxel volume; equivalent diameter (6 V / pi)^(1/3), accepted within
//    bead_diameter_mm * (1 +- size_tolerance).
// 4. Shape: sphericity = sqrt(lambda_min / lambda_max) * min(1, V / V_ellipsoid) from the second
//    moments (lambda) of the half-maximum voxels, V_ellipsoid = 4/3 pi prod sqrt(5 lambda_k) the
//    solid ellipsoid with the same moments: 1 for a ball, ~0.9 for a cube, small for rods, plates
//    and irregular blobs. Below min_sphericity is rejected.
// 5. Uncertainty: 1-sigma 3D localisation error estimated from the noise,
//    sigma^2 = sigma_n^2 sum_i |x_i - c|^2 / (sum w_i)^2 (noise propagation through the centroid),
//    combined with a sampling floor of 0.01 voxel per axis; this is the FLE of the image side.
// Blobs whose refinement mask reaches the volume edge are rejected (their centroid would be cut).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "trident/sdk/volume.hpp"

namespace trident::registration {

struct BeadDetectionOptions {
    double threshold_hu = 2000;
    double bead_diameter_mm = 1.5;
    double size_tolerance = 0.5;  // relative, on the equivalent diameter
    double min_sphericity = 0.6;
};

struct DetectedBead {
    Eigen::Vector3d center_mm = Eigen::Vector3d::Zero();  // image (LPS) frame
    double volume_mm3 = 0.0;
    double equivalent_diameter_mm = 0.0;
    double sphericity = 0.0;
    double uncertainty_mm = 0.0;  // 1-sigma localisation estimate (3D RMS)
    double peak_hu = 0.0;
};

struct BeadDetection {
    std::vector<DetectedBead> beads;    // in the order found (k, then j, then i of the first voxel)
    std::vector<std::string> rejected;  // why each rejected blob was rejected, with its position
};

// Throws RegistrationRefused (INVALID_INPUT) on an empty or inconsistent volume or bad options.
BeadDetection detectBeads(const trident::Volume& volume, const BeadDetectionOptions& options = {});

}  // namespace trident::registration
