#pragma once
// Calibration targets rendered in the simulated rig (camera calibration, paper section 2.1.1): a
// planar board lit in NIR (white squares bright, black squares dark, the plate's white margin
// bright, nothing behind it but the dark background), integrated over each pixel by supersampling,
// blurred (Gaussian) and quantised with read noise like the LED renderer. Deterministic with the seed.
//
// Target frame: the board plane is z = 0, x along the board's columns, y along its rows (mm); the
// board faces the cameras along -z of its frame (OpenCV's convention for calibration objects).
// This library knows no OpenCV: a ChArUco board comes in as an albedo raster (TEXTURE).
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "trident/camera/rig.hpp"
#include "trident/sdk/image.hpp"

namespace trident::image_simulation {

struct PlanarTarget {
    enum class Pattern { CHESSBOARD, TEXTURE };
    Pattern pattern = Pattern::CHESSBOARD;
    // The plate: [x_min, x_max] x [y_min, y_max] mm in the target frame.
    double x_min_mm = 0, y_min_mm = 0, x_max_mm = 0, y_max_mm = 0;
    // CHESSBOARD: inner corners cols x rows, corner (c, r) at (c s, r s); squares (i, j) for
    // i in [-1, cols - 1], j in [-1, rows - 1] cover [i s, (i + 1) s] x [j s, (j + 1) s] and are black
    // when i + j is even (so the square diagonally outside corner (0, 0) is black); the rest of the
    // plate is white.
    int cols = 0, rows = 0;
    double square_mm = 0;
    // TEXTURE: row-major 8-bit albedo (0 black, 255 white) spanning the plate rectangle.
    int texture_width = 0, texture_height = 0;
    std::vector<std::uint8_t> texture;

    // Albedo in [0, 1] at a point of the plate (x, y in mm); -1 off the plate.
    double albedo(double x_mm, double y_mm) const;
};

// A chessboard of cols x rows inner corners with a white margin of `margin_mm` around its squares.
PlanarTarget chessboardTarget(int cols, int rows, double square_mm, double margin_mm);

struct TargetLighting {
    double white_dn = 200.0;       // plate albedo 1
    double black_dn = 25.0;        // plate albedo 0
    double background_dn = 10.0;   // off the plate
    double blur_sigma_px = 0.8;    // optics and defocus (Gaussian sigma)
    double read_noise_dn = 2.0;    // Gaussian sigma
};

// Renders the target at `target_to_world` (world = the rig's frame) in every camera of `rig`:
// Mono8 images by camera name. Cameras that do not see the plate get the background with noise.
// Deterministic: depends only on the arguments (the noise on (seed, camera index)).
std::map<std::string, Image> renderTarget(const camera::CameraRig& rig, const PlanarTarget& target,
                                          const Eigen::Isometry3d& target_to_world, std::uint64_t seed,
                                          const TargetLighting& lighting = {});

// Whether the whole plate is in front of `cam` and inside its image, at least margin_px from the border.
bool targetFullyVisible(const camera::CameraModel& cam, const PlanarTarget& target,
                        const Eigen::Isometry3d& target_to_world, double margin_px = 10.0);

struct PoseSpreadSpec {
    double depth_min_mm = 560.0;   // board centre depth in the world (middle camera) frame
    double depth_max_mm = 1360.0;  // (the working volume of BRIEF section 5 is 540-1380 mm)
    double max_tilt_deg = 40.0;    // board normal away from the direction to the middle camera
    double margin_px = 12.0;       // plate at least this far inside every camera's image
};

// n board poses (target -> world) spread over the working volume: depths stratified over
// [depth_min, depth_max], lateral offsets and tilts (up to max_tilt about a random in-plane axis,
// plus a random roll) drawn at random, each pose redrawn until the whole plate is visible in every
// camera of `rig`. Deterministic with the seed. Throws trident::Error if a stratum cannot be filled.
std::vector<Eigen::Isometry3d> boardPosesForCalibration(const camera::CameraRig& rig, const PlanarTarget& target,
                                                        int n, std::uint64_t seed,
                                                        const PoseSpreadSpec& spread = {});

}  // namespace trident::image_simulation
