#pragma once
// Trinocular camera calibration (paper section 2.1.1, eqs. 1-6): Zhang's method per camera
// (cv::calibrateCamera), outlier views dropped, each camera's pose relative to the world camera (the
// middle one) from the views they share (eqs. 4-6), then one bundle adjustment (Ceres, Huber loss) of
// all intrinsics, extrinsics and board poses. Too few usable views is refused with the reason.
#include <filesystem>
#include <functional>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "trident/camera/rig.hpp"
#include "trident/camera_calibration/board.hpp"
#include "trident/config/json_reader.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::camera_calibration {

// A calibration that cannot be done with the data given; what() says why, as a sentence.
class CalibrationRefused : public Error {
public:
    using Error::Error;
};

struct CalibrationOptions {
    std::string world_camera = "middle";  // its frame is the world (R = I, t = 0)
    int min_views = 6;                    // usable views per camera
    int min_shared_views = 3;             // views each camera shares with the world camera
    int min_points = 6;                   // corners for a view to count
    bool fix_k3 = true;                   // estimate k1, k2, p1, p2 only (k3 = 0)
    double outlier_factor = 3.0;          // a view is an outlier above factor x median view RMS ...
    double outlier_min_px = 1.0;          // ... and above this
    double huber_px = 1.0;                // robust loss scale of the bundle adjustment
    int grid_cols = 8, grid_rows = 6;     // image coverage grid
    double min_image_coverage = 0.5;      // warn below this fraction of grid cells holding a corner
    double depth_min_mm = 540.0, depth_max_mm = 1380.0;  // working depth (BRIEF section 5)
    double min_depth_coverage = 0.5;      // warn below this fraction of the working depth spanned
    int max_iterations = 100;             // bundle adjustment
};

struct CalibrationReport {
    std::map<std::string, double> camera_rms_px;                // after the bundle adjustment
    std::map<std::string, double> zhang_rms_px;                 // single-camera calibration
    // Indexed by view (0 .. views - 1); NaN where the camera did not see it or it was dropped.
    std::map<std::string, std::vector<double>> view_rms_px;
    std::vector<std::string> dropped_views, warnings;
    double ba_rms_px = 0;
    int views_used = 0;       // board poses in the bundle adjustment
    int ba_iterations = 0;
    std::map<std::string, double> image_coverage;   // fraction of grid cells with a corner
    double depth_min_seen_mm = 0, depth_max_seen_mm = 0;
};

struct RigCalibration {
    camera::CameraRig rig;
    CalibrationReport report;
};

using Progress = std::function<void(const std::string& stage, int done, int total)>;

// views[v][camera] = greyscale image of board pose v in that camera (empty Mat = not seen).
RigCalibration calibrateRig(const std::vector<std::map<std::string, cv::Mat>>& views, const BoardSpec& spec,
                            const Progress& progress = {}, const CalibrationOptions& options = {});
// The same from detections; image_sizes gives each camera's (width, height).
RigCalibration calibrateRigFromDetections(const std::vector<ViewDetection>& detections,
                                          const std::map<std::string, cv::Size>& image_sizes,
                                          const CalibrationOptions& options = {}, const Progress& progress = {});

// Reprojection RMS (px) of detections through a camera with the board at (rvec, tvec).
double reprojectionRms(const camera::CameraModel& cam, const ViewDetection& det, const cv::Mat& rvec,
                       const cv::Mat& tvec);

config::Json toJson(const CalibrationReport& report);

// OpenCV YAML (cv::FileStorage): "world", "cameras" (names), and per camera <name>_image_size,
// <name>_camera_matrix, <name>_distortion_coefficients, <name>_R, <name>_t (x_cam = R X_world + t, mm).
void saveOpenCvYaml(const camera::CameraRig& rig, const std::filesystem::path& path);
// Throws ConfigError naming the file and the node when it is not such a file.
camera::CameraRig loadOpenCvYaml(const std::filesystem::path& path);

}  // namespace trident::camera_calibration
