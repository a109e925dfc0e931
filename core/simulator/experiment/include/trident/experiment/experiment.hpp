#pragma once
// The simulated phantom experiment (paper section 3, steps 1-7), end to end through the real pipeline:
// camera calibration from rendered board views, handpiece calibration (endpoint, axis) from rendered
// pivoting, the CBCT phantom and its fiducials found in the volume, a plan at site 46, registration by
// touching the tube's fiducials or by tracing the teeth (the site's registration plugin of that input
// kind), a simulated operator drilling by the guidance alone, and the deviation of the hole (made by the
// true tool pose) from the plan in the true image frame; optionally also as the paper measured it, from a
// post-operative CBCT of the drilled phantom through the site's post-op evaluator.
//
// Nothing the operator or the navigation uses comes from the truth: the rig, the instrument model, the
// fiducials, the registration and every pose are the ones the pipeline computed from rendered frames.
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "trident/camera/simulated_rig.hpp"
#include "trident/config/json_reader.hpp"

namespace trident::kernel {
class PatientRoles;
}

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
    double short_drill_mm = 20.0, long_drill_mm = 32.0, mounted_drill_mm = 26.0;  // nominal lengths
    double drill_length_tolerance_mm = 0.05;  // sigma of each drill's true length about its nominal one
    double pivot_slip_mm = 0.05;              // sigma (per axis) of the ball's slip in the divot, per pivot pose
    // The templates as built: each LED of the handpiece and reference templates sits this far (sigma, per
    // axis) from its designed position; the tracker knows only the design.
    double template_as_built_mm = 0.05;
    // Step 3: phantom and plan.
    double voxel_mm = 0.2;
    std::string implant_id = "GBL-3.3x8";  // the longest line that keeps the 2 mm nerve margin at the phantom's 46
    // The mandibular canal as traced in the CBCT, which the plan check and the nerve alarm use: a common
    // offset and a per-point scatter, each of this sigma per axis (0: the true canal).
    double canal_trace_error_mm = 0.3;
    // Step 4: registration.
    std::string registration = "fiducial";  // "fiducial": touch the tube's beads; "trace": trace the teeth
    bool registration_ideal = false;       // use the true reference -> image transform
    double touch_error_mm = 0.1;           // sigma of where the tip really touches each fiducial (per axis)
    double image_fle_scale = 1.0;          // multiplies the CBCT noise (fiducial localisation in the image)
    double cbct_blur_mm = 0.25;            // the CBCT's Gaussian point spread (sigma)
    double cbct_scatter_hu = 40.0;         // the CBCT's scatter: cupping towards the centre of the field
    int touch_frames = 4;                  // frames tracked per touch (fiducial or landmark)
    // Trace registration: teeth 47, 45, 44, 43 traced, cusp tips of 47, 43, 33 touched for the coarse start.
    double trace_noise_mm = 0.1;           // sigma (per axis) of where the tip really is on the enamel while tracing
    int trace_points_per_tooth = 150;
    double trace_outlier_fraction = 0.0;   // trace points lifted 1.5 .. 5 mm off the surface
    double landmark_touch_error_mm = 0.5;  // sigma (per axis) of where the tip touches each cusp tip
    // Step 5: drilling.
    bool operator_on = true;
    double tremor_mm = 0.1;                // hand tremor, per axis and frame
    double tremor_deg = 0.3;               // angular tremor, per frame
    double jitter_mm = 0.03;               // drill jitter, per axis and frame
    double operator_gain = 0.5;            // fraction of the displayed error corrected per frame
    double in_bone_tremor_scale = 0.3;     // lateral tremor reaching the tip once the drill runs in its own hole
    // The drill bends under the operator's lateral load: its tip deflects across its axis by up to this much
    // (sigma of the full-depth deflection, per trial), growing with the depth drilled; navigation sees the
    // straight drill.
    double drill_bending_mm = 0.05;
    int approach_frames = 30;
    int drill_frames = 60;
    double head_motion_mm = 1.0, head_motion_deg = 0.5;  // slow sinusoidal head movement amplitude
    // Capture to screen: the operator acts on guidance this old (the clinical app's measured latency to the
    // screen, docs/user-guide.md; 0: the frame's own guidance).
    double guidance_latency_ms = 42.0;
    double blocked_fraction = 0.0;         // fraction of drilling frames with one camera blocked
    std::string blocked_camera = "right";
    // Step 6: measuring the hole.
    int hole_points = 25;
    double hole_measurement_sigma_mm = 0.03;
    // "true_path": the deviations from the true drilled path only; "postop_ct": also as the paper measured
    // them, from a post-operative CBCT of the drilled phantom (the implant along the true path) through the
    // site's post-op evaluator.
    std::string measure = "true_path";
    double postop_voxel_mm = 0.4;
    double postop_noise_hu = 30.0;
    double postop_streak_hu = 350.0;
    double postop_rotation_deg = 3.0;      // the phantom repositioned in the post-op scanner (random axis)
    double postop_shift_mm = 3.0;          // ... and shifted (random direction)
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
    // Registration: "fiducial", "trace" or "ideal". For a trace: fre = surface RMS, points used / rejected
    // of the trace, tracker_noise_mm the per-frame tip noise measured on the landmark touches.
    std::string registration = "ideal";
    double registration_fre_mm = 0, predicted_tre_mm = 0, true_tre_mm = 0;
    std::optional<double> surface_rms_mm;
    int points_used = 0, points_rejected = 0;
    double tracker_noise_mm = 0, registration_seconds = 0;
    int frames = 0, degraded_frames = 0, invalid_frames = 0, blocked_frames = 0;
    bool completed = true;  // false: the operator never reached the displayed apex
    // measure == "postop_ct": the deviations measured by the post-op evaluator (pre-op image frame).
    struct Measured {
        bool accepted = false;
        std::string refusal, message;  // when refused
        double entry_mm = 0, exit_mm = 0, angle_deg = 0, depth_mm = 0;
        // Against the post-op generator's truth: the evaluator's registration at the implant's entry and apex
        // (the larger), and where it found the implant's entry and apex (pre-op frame).
        double registration_error_mm = 0, entry_error_mm = 0, apex_error_mm = 0;
        double seconds = 0;            // generating the post-op scan and evaluating it
    };
    std::optional<Measured> measured;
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
    Stats entry, exit, angle, depth;  // from the true drilled path
    // measure == "postop_ct", over the trials whose evaluation was accepted: the measured deviations and
    // |measured - true| of each.
    struct Measurement {
        Stats entry, exit, angle;
        Stats entry_error, exit_error, angle_error;
        int refused = 0;
    };
    std::optional<Measurement> measurement;
    double seconds = 0;
};

using Progress = std::function<void(const std::string& stage, int done, int total)>;
// With `log_dir`, each trial's navigation session log is written there (trial_NN.jsonl, replayable).
// The plan check and the registration go through `roles` (a site's plugins; null: the bundled defaults).
ExperimentResult runExperiment(const ExperimentConfig& config, const Progress& progress = {},
                               const std::filesystem::path& log_dir = {}, const kernel::PatientRoles* roles = nullptr);

// report.json / report.csv / report.html in `out`; `budget` (may be empty) adds the error-budget table
// (with a "measurement" line, true vs post-op CT, when the first line measured post-op CTs).
struct BudgetLine {
    std::string source;  // "all sources", "camera calibration ideal", ...
    ExperimentResult result;
};
// Only the first line ("all sources") measures post-op CTs; the others use the true path.
std::vector<BudgetLine> runBudget(const ExperimentConfig& config, const Progress& progress = {},
                                  const std::filesystem::path& log_dir = {}, const kernel::PatientRoles* roles = nullptr);
config::Json toJson(const ExperimentResult& r);
// Writes report.json, report.csv and report.html into `out` through the site's reporter plugin: the trials'
// plans and drilled axes, the experiment's fields of report.json (toJson, and "budget" when one was run) and
// its HTML sections (the paper's Table 2, the budget, the steps, the measurement); `plots` sets the reporter's
// renderer ("auto", "vtk" or "svg"; empty: the site's setting). Returns report.json as written (its "plots"
// say which renderer drew).
config::Json writeReport(const ExperimentResult& r, const std::vector<BudgetLine>& budget,
                         const std::filesystem::path& out, const kernel::PatientRoles& roles,
                         const std::string& plots = "");

}  // namespace trident::experiment
