#pragma once
// LED-wand calibration of the rig's extrinsics (paper section 2.1.1, eqs. 1-6, with the world = the
// middle camera's frame). Behind 850 nm filters a printed board is hard to see, so the rig is calibrated
// with a wand of three collinear LEDs at known, unequal spacings waved through the working volume:
//   1. per frame and camera, the LED blobs (core/optical/detection) are searched for one collinear triple whose
//      unequal spacings tell the wand's ends apart (LED order of the wand file);
//   2. each camera's pose relative to the world camera from the essential matrix of the wand LEDs
//      (cv::findEssentialMat, cv::recoverPose on undistorted points, given intrinsics), the scale from
//      the known wand length;
//   3. a bundle adjustment (Ceres, Huber loss) of the camera poses (and optionally fx, fy, cx, cy, k1,
//      k2) and every wand pose, with the LEDs held at their known offsets along the wand (the wand
//      length is a hard constraint); frames with outlying reprojection errors are dropped and named;
//   4. the report: reprojection RMS per camera, the wand length triangulated freely in every frame
//      (mean / std / worst error), frames used and rejected with the reason.
// Too few frames, or wand positions that cover too little of the images or of the working depth, are
// refused (CalibrationRefused) with the reason.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "trident/camera/rig.hpp"
#include "trident/camera_calibration/calibration.hpp"
#include "trident/config/json_reader.hpp"
#include "trident/detection/params.hpp"
#include "trident/sdk/image.hpp"

namespace trident::camera_calibration {

// {"kind": "wand", "leds_mm": [0, 90, 250], "led_diameter_mm": 3}: LED centres along the wand (mm),
// strictly increasing, the two spacings unequal (shorter / longer at most 0.8) so the ends are known.
// led_diameter_mm is for the simulator only.
struct WandSpec {
    std::vector<double> leds_mm = {0.0, 90.0, 250.0};
    double led_diameter_mm = 3.0;
    double lengthMm() const { return leds_mm.back() - leds_mm.front(); }
};

WandSpec readWandSpec(const config::JsonReader& root);
WandSpec loadWandSpec(const std::filesystem::path& path);
config::Json toJson(const WandSpec& spec);
void saveWandSpec(const WandSpec& spec, const std::filesystem::path& path);
// Throws ConfigError(where, ...) naming the field when the wand is unusable.
void validate(const WandSpec& spec, const std::string& where);

struct WandDetection {
    std::string camera;
    int frame = 0;
    std::array<Eigen::Vector2d, 3> pixels;  // distorted pixels of the LEDs, in the order of leds_mm
};

// The wand among the blob centres (distorted pixels) of one image, or the reason it is not there.
struct WandSearch {
    std::optional<WandDetection> detection;
    std::string reason;
};
// Collinear within collinear_tol_px (+1% of the wand's image length) after undistortion with
// `intrinsics`; exactly one such triple whose spacing ratio tells the ends apart.
WandSearch findWand(const std::vector<Eigen::Vector2d>& blobs, const camera::Intrinsics& intrinsics,
                    const WandSpec& spec, double collinear_tol_px = 3.0);
// LED blobs with core/optical/detection, then findWand.
WandSearch detectWand(const Image& image, const camera::Intrinsics& intrinsics, const WandSpec& spec,
                      const detection::DetectionParams& params = {}, double collinear_tol_px = 3.0);

struct WandCalibrationOptions {
    std::string world_camera = "middle";  // its frame is the world (R = I, t = 0)
    int min_frames = 20;                  // frames each camera shares with the world camera
    bool refine_intrinsics = false;       // also fx, fy, cx, cy, k1, k2 of every camera
    double huber_px = 1.0;                // robust loss scale of the bundle adjustment
    double collinear_tol_px = 3.0;
    double essential_threshold_px = 2.0;  // RANSAC threshold of the essential matrix
    double min_inlier_fraction = 0.3;     // of the shared LED detections, else refused
    double outlier_factor = 4.0;          // a frame is dropped above factor x median frame RMS ...
    double outlier_min_px = 1.0;          // ... and above this
    int grid_cols = 8, grid_rows = 6;     // image coverage grid
    double min_image_coverage = 0.35;     // refused below this fraction of grid cells holding an LED
    double depth_min_mm = 540.0, depth_max_mm = 1380.0;  // working depth (BRIEF section 5)
    double min_depth_coverage = 0.3;      // refused below this fraction of the working depth spanned
    double warn_coverage = 0.5;           // warned below this (image and depth)
    int max_iterations = 200;             // bundle adjustment
    detection::DetectionParams detection;
};

struct WandCalibrationReport {
    std::map<std::string, double> camera_rms_px;     // after the bundle adjustment
    std::map<std::string, int> camera_frames;        // frames in which each camera saw the wand
    std::map<std::string, int> essential_inliers;    // LED detections agreeing with the essential matrix
    std::map<std::string, double> image_coverage;    // fraction of grid cells holding an LED
    double ba_rms_px = 0;
    int ba_iterations = 0;
    int frames_total = 0, frames_used = 0;
    std::vector<std::string> rejected, warnings;     // rejected: "frame 3 in left: ..." / "frame 7: ..."
    double wand_length_mm = 0;
    // Measured wand length (end LEDs triangulated independently in each used frame) minus the true one.
    double length_error_mean_mm = 0, length_error_std_mm = 0, length_error_worst_mm = 0;  // worst = max |e|
    double depth_min_seen_mm = 0, depth_max_seen_mm = 0;
    bool intrinsics_refined = false;
};

struct WandCalibration {
    camera::CameraRig rig;
    WandCalibrationReport report;
};

// Frame v (0 .. n-1): images by camera name; a camera absent from the map gave no frame.
using FrameReader = std::function<std::map<std::string, Image>(std::size_t v)>;

// intrinsics: every camera to calibrate (K, dist and image size; from a prior calibration or nominal).
WandCalibration calibrateRigWand(std::size_t frames, const FrameReader& read, const WandSpec& spec,
                                 const std::map<std::string, camera::Intrinsics>& intrinsics,
                                 const WandCalibrationOptions& options = {}, const Progress& progress = {});
// The same from detections (frame = 0 .. frames - 1); `rejected` lists detection failures for the report.
WandCalibration calibrateRigWandFromDetections(const std::vector<WandDetection>& detections, int frames,
                                               const WandSpec& spec,
                                               const std::map<std::string, camera::Intrinsics>& intrinsics,
                                               const WandCalibrationOptions& options = {},
                                               const Progress& progress = {},
                                               const std::vector<std::string>& rejected = {});

config::Json toJson(const WandCalibrationReport& report);

// fx = fy = focal_px, principal point at the image centre, no distortion.
camera::Intrinsics nominalIntrinsics(int width, int height, double focal_px);

// A folder of frames in the BRIEF section 4 layout, read one frame at a time.
struct FrameFolder {
    std::filesystem::path dir;
    std::vector<std::uint64_t> indices;
    std::set<std::string> cameras;
    std::map<std::string, Image> read(std::size_t v) const;
};
// Throws ConfigError naming the folder when it holds no frames.
FrameFolder openFrameFolder(const std::filesystem::path& dir);

struct SimulatedWandFrames {
    std::vector<Eigen::Isometry3d> wand_to_world;  // per frame; the LEDs on the wand's x axis
};

// Renders n wand poses spread over the working volume (image_simulation::wandPosesForCalibration) with the
// LED renderer of the tracker (image_simulation::ImageSimulator, same blur and noise as tool LEDs) and writes
// DIR/NNNNNN_<camera>.png, DIR/wand.json, DIR/truth_calibration.json (the rig, BRIEF section 4) and
// DIR/truth_wand_poses.json. Deterministic with the seed.
SimulatedWandFrames writeSimulatedWandFrames(const std::filesystem::path& dir, const camera::CameraRig& rig,
                                             const WandSpec& spec, int n, std::uint64_t seed,
                                             const Progress& progress = {});

}  // namespace trident::camera_calibration
