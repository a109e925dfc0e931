#pragma once
// The simulated phantom experiment (paper section 3, steps 1-7), end to end through the real pipeline:
// camera calibration from rendered board views, handpiece calibration (endpoint, axis) from rendered
// pivoting, the CBCT phantom and its fiducials found in the volume, a plan at site 46, registration by
// touching the tube's fiducials, a simulated operator drilling by the guidance alone, and the deviation
// of the hole (made by the true tool pose) from the plan in the true image frame.
//
// Nothing the operator or the navigation uses comes from the truth: the rig, the instrument model, the
// fiducials, the registration and every pose are the ones the pipeline computed from rendered frames.
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "trident/camera/simulated_rig.hpp"
#include "trident/config/json_reader.hpp"
#include "trident/deviation/report.hpp"

namespace trident::experiment {

struct ExperimentConfig {
    int trials = 10;
    std::uint64_t seed = 1;
    camera::RigSpec rig;                   // BRIEF section 5
    double read_noise_dn = 2.0;            // sensor read noise: what the LED centroid noise comes from
    double centroid_noise_scale = 1.0;     // multiplies read_noise_dn (error-budget sweeps)
    // Step 1: camera calibration.
    bool camera_calibration_ideal = false;  // use the true rig
    int board_views = 14;
    // Step 2: instrument calibration (short and long ball drill, then the mounted drill by eq. 18).
    bool instrument_calibration_ideal = false;
    int pivot_poses = 60;                  // per ball drill
    double pivot_spread_deg = 30.0;
    double short_drill_mm = 20.0, long_drill_mm = 32.0, mounted_drill_mm = 26.0;
    // Step 3: phantom and plan.
    double voxel_mm = 0.2;
    std::string implant_id = "GBL-3.3x8";  // the longest line that keeps the 2 mm nerve margin at the phantom's 46
    // Step 4: registration.
    bool registration_ideal = false;       // use the true reference -> image transform
    double touch_error_mm = 0.1;           // sigma of where the tip really touches each fiducial (per axis)
    double image_fle_scale = 1.0;          // multiplies the CBCT noise (fiducial localisation in the image)
    int touch_frames = 4;
    // Step 5: drilling.
    bool operator_on = true;
    double tremor_mm = 0.1;                // hand tremor, per axis and frame
    double tremor_deg = 0.3;               // angular tremor, per frame
    double jitter_mm = 0.03;               // drill jitter, per axis and frame
    double operator_gain = 0.5;            // fraction of the displayed error corrected per frame
    double in_bone_tremor_scale = 0.3;     // lateral tremor reaching the tip once the drill runs in its own hole
    int approach_frames = 30;
    int drill_frames = 60;
    double head_motion_mm = 1.0, head_motion_deg = 0.5;  // slow sinusoidal head movement amplitude
    double blocked_fraction = 0.0;         // fraction of drilling frames with one camera blocked
    std::string blocked_camera = "right";
    // Step 6: measuring the hole.
    int hole_points = 25;
    double hole_measurement_sigma_mm = 0.03;
};

// Reads the JSON config (every key optional, unknown keys are errors naming the field).
ExperimentConfig readConfig(const config::JsonReader& root);
ExperimentConfig loadConfig(const std::filesystem::path& file);
config::Json toJson(const ExperimentConfig& c);

struct TrialOutcome {
    int index = 0;
    Eigen::Vector3d planned_entry = Eigen::Vector3d::Zero(), planned_apex = Eigen::Vector3d::Zero();
    Eigen::Vector3d actual_entry = Eigen::Vector3d::Zero(), actual_apex = Eigen::Vector3d::Zero();
    double entry_mm = 0, exit_mm = 0, angle_deg = 0, depth_mm = 0, lateral_exit_mm = 0;
    double registration_fre_mm = 0, predicted_tre_mm = 0, true_tre_mm = 0;
    int frames = 0, degraded_frames = 0, invalid_frames = 0, blocked_frames = 0;
    bool completed = true;  // false: the operator never reached the displayed apex
};

struct Stats {
    double mean = 0, std = 0, max = 0;
    int n = 0;
};
Stats statsOf(const std::vector<double>& v);

struct ExperimentResult {
    ExperimentConfig config;
    config::Json steps;  // what each pipeline step measured (calibration RMS, tip error, fiducials, plan)
    std::vector<TrialOutcome> trials;
    Stats entry, exit, angle, depth;
    double seconds = 0;
};

using Progress = std::function<void(const std::string& stage, int done, int total)>;
// With `log_dir`, each trial's navigation session log is written there (trial_NN.jsonl, replayable).
ExperimentResult runExperiment(const ExperimentConfig& config, const Progress& progress = {},
                               const std::filesystem::path& log_dir = {});

// report.json / report.csv / report.html in `out`; `budget` (may be empty) adds the error-budget table.
struct BudgetLine {
    std::string source;  // "all sources", "camera calibration ideal", ...
    ExperimentResult result;
};
std::vector<BudgetLine> runBudget(const ExperimentConfig& config, const Progress& progress = {},
                                  const std::filesystem::path& log_dir = {});
config::Json toJson(const ExperimentResult& r);
// The trials as deviation records (plan and actual axis in the image frame), for the report's plots.
std::vector<deviation::TrialRecord> trialRecords(const ExperimentResult& r);
// `plots` are the report's figures (default: the built-in SVG ones); the page and report.json's
// "plots" say which renderer drew them.
void writeReport(const ExperimentResult& r, const std::vector<BudgetLine>& budget, const std::filesystem::path& out,
                 const deviation::ReportPlots& plots = {});

}  // namespace trident::experiment
