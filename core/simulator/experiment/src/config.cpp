#include <cmath>

#include "trident/experiment/experiment.hpp"

namespace trident::experiment {

ExperimentConfig readConfig(const config::JsonReader& r) {
    r.expectObject({"trials", "seed", "read_noise_dn", "centroid_noise_scale", "camera_calibration_ideal",
                    "board_views", "instrument_calibration_ideal", "pivot_poses", "pivot_spread_deg",
                    "short_drill_mm", "long_drill_mm", "mounted_drill_mm", "drill_length_tolerance_mm", "pivot_slip_mm", "template_as_built_mm", "drill_bending_mm",
                    "voxel_mm", "implant_id", "canal_trace_error_mm", "registration_ideal", "touch_error_mm",
                    "image_fle_scale", "cbct_blur_mm", "cbct_scatter_hu", "touch_frames", "operator_on",
                    "tremor_mm", "tremor_deg", "jitter_mm", "operator_gain", "approach_frames", "drill_frames",
                    "head_motion_mm", "head_motion_deg", "guidance_latency_ms", "blocked_fraction", "blocked_camera",
                    "hole_points", "hole_measurement_sigma_mm", "triangular_rig", "in_bone_tremor_scale", "registration",
                    "trace_noise_mm", "trace_points_per_tooth", "trace_outlier_fraction", "landmark_touch_error_mm",
                    "measure", "postop_voxel_mm", "postop_noise_hu", "postop_streak_hu", "postop_rotation_deg",
                    "postop_shift_mm"});
    ExperimentConfig c;
    const auto integer = [&](const char* k, int fallback, int lo, int hi) {
        return static_cast<int>(r.optionalInteger(k, fallback, lo, hi));
    };
    c.trials = integer("trials", c.trials, 1, 1000);
    c.seed = static_cast<std::uint64_t>(r.optionalInteger("seed", 1, 0, std::int64_t{1} << 62));
    c.read_noise_dn = r.optionalNumber("read_noise_dn", c.read_noise_dn, 0, 50);
    c.centroid_noise_scale = r.optionalNumber("centroid_noise_scale", c.centroid_noise_scale, 0, 20);
    c.camera_calibration_ideal = r.optionalBool("camera_calibration_ideal", c.camera_calibration_ideal);
    c.board_views = integer("board_views", c.board_views, 6, 200);
    c.instrument_calibration_ideal = r.optionalBool("instrument_calibration_ideal", c.instrument_calibration_ideal);
    c.pivot_poses = integer("pivot_poses", c.pivot_poses, 10, 5000);
    c.pivot_spread_deg = r.optionalNumber("pivot_spread_deg", c.pivot_spread_deg, 5, 60);
    c.short_drill_mm = r.optionalNumber("short_drill_mm", c.short_drill_mm, 1, 100);
    c.long_drill_mm = r.optionalNumber("long_drill_mm", c.long_drill_mm, 1, 100);
    c.mounted_drill_mm = r.optionalNumber("mounted_drill_mm", c.mounted_drill_mm, 1, 100);
    c.drill_length_tolerance_mm = r.optionalNumber("drill_length_tolerance_mm", c.drill_length_tolerance_mm, 0.0, 2.0);
    c.pivot_slip_mm = r.optionalNumber("pivot_slip_mm", c.pivot_slip_mm, 0.0, 2.0);
    c.template_as_built_mm = r.optionalNumber("template_as_built_mm", c.template_as_built_mm, 0.0, 1.0);
    c.drill_bending_mm = r.optionalNumber("drill_bending_mm", c.drill_bending_mm, 0.0, 2.0);
    if (c.long_drill_mm <= c.short_drill_mm) r.fail("long_drill_mm", "must be longer than short_drill_mm");
    c.voxel_mm = r.optionalNumber("voxel_mm", c.voxel_mm, 0.1, 1.0);
    c.implant_id = r.optionalString("implant_id").value_or(c.implant_id);
    c.canal_trace_error_mm = r.optionalNumber("canal_trace_error_mm", c.canal_trace_error_mm, 0.0, 5.0);
    c.registration = r.optionalString("registration").value_or(c.registration);
    if (c.registration != "fiducial" && c.registration != "trace")
        r.fail("registration", "expected fiducial or trace, got '" + c.registration + "'");
    c.registration_ideal = r.optionalBool("registration_ideal", c.registration_ideal);
    c.touch_error_mm = r.optionalNumber("touch_error_mm", c.touch_error_mm, 0, 5);
    c.image_fle_scale = r.optionalNumber("image_fle_scale", c.image_fle_scale, 0, 20);
    c.cbct_blur_mm = r.optionalNumber("cbct_blur_mm", c.cbct_blur_mm, 0.0, 2.0);
    c.cbct_scatter_hu = r.optionalNumber("cbct_scatter_hu", c.cbct_scatter_hu, 0.0, 500.0);
    c.touch_frames = integer("touch_frames", c.touch_frames, 1, 100);
    c.trace_noise_mm = r.optionalNumber("trace_noise_mm", c.trace_noise_mm, 0, 2);
    // At least 100 points over the 4 teeth after trimming (the trace method's minimum).
    c.trace_points_per_tooth = integer("trace_points_per_tooth", c.trace_points_per_tooth, 30, 2000);
    c.trace_outlier_fraction = r.optionalNumber("trace_outlier_fraction", c.trace_outlier_fraction, 0, 0.5);
    c.landmark_touch_error_mm = r.optionalNumber("landmark_touch_error_mm", c.landmark_touch_error_mm, 0, 5);
    c.operator_on = r.optionalBool("operator_on", c.operator_on);
    c.tremor_mm = r.optionalNumber("tremor_mm", c.tremor_mm, 0, 5);
    c.tremor_deg = r.optionalNumber("tremor_deg", c.tremor_deg, 0, 10);
    c.jitter_mm = r.optionalNumber("jitter_mm", c.jitter_mm, 0, 5);
    c.operator_gain = r.optionalNumber("operator_gain", c.operator_gain, 0.05, 1.0);
    c.in_bone_tremor_scale = r.optionalNumber("in_bone_tremor_scale", c.in_bone_tremor_scale, 0, 1);
    c.approach_frames = integer("approach_frames", c.approach_frames, 5, 10000);
    c.drill_frames = integer("drill_frames", c.drill_frames, 5, 10000);
    c.head_motion_mm = r.optionalNumber("head_motion_mm", c.head_motion_mm, 0, 20);
    c.head_motion_deg = r.optionalNumber("head_motion_deg", c.head_motion_deg, 0, 10);
    c.guidance_latency_ms = r.optionalNumber("guidance_latency_ms", c.guidance_latency_ms, 0.0, 1000.0);
    c.blocked_fraction = r.optionalNumber("blocked_fraction", c.blocked_fraction, 0, 1);
    c.blocked_camera = r.optionalString("blocked_camera").value_or(c.blocked_camera);
    if (c.blocked_camera != "left" && c.blocked_camera != "middle" && c.blocked_camera != "right")
        r.fail("blocked_camera", "expected left, middle or right, got '" + c.blocked_camera + "'");
    c.hole_points = integer("hole_points", c.hole_points, 3, 10000);
    c.hole_measurement_sigma_mm = r.optionalNumber("hole_measurement_sigma_mm", c.hole_measurement_sigma_mm, 0, 2);
    c.measure = r.optionalString("measure").value_or(c.measure);
    if (c.measure != "true_path" && c.measure != "postop_ct")
        r.fail("measure", "expected true_path or postop_ct, got '" + c.measure + "'");
    c.postop_voxel_mm = r.optionalNumber("postop_voxel_mm", c.postop_voxel_mm, 0.1, 2.0);
    c.postop_noise_hu = r.optionalNumber("postop_noise_hu", c.postop_noise_hu, 0, 500);
    c.postop_streak_hu = r.optionalNumber("postop_streak_hu", c.postop_streak_hu, 0, 3000);
    c.postop_rotation_deg = r.optionalNumber("postop_rotation_deg", c.postop_rotation_deg, 0, 30);
    c.postop_shift_mm = r.optionalNumber("postop_shift_mm", c.postop_shift_mm, 0, 30);
    c.rig.triangular = r.optionalBool("triangular_rig", false);
    return c;
}

ExperimentConfig loadConfig(const std::filesystem::path& file) {
    const auto json = config::readJsonFile(file);
    return readConfig(config::JsonReader(json, file.string()));
}

config::Json toJson(const ExperimentConfig& c) {
    return {{"trials", c.trials},
            {"seed", c.seed},
            {"rig",
             {{"baseline_mm", c.rig.baseline_mm},
              {"verge_distance_mm", c.rig.verge_distance_mm},
              {"image_size", {c.rig.width_px, c.rig.height_px}},
              {"pixel_pitch_mm", c.rig.pixel_pitch_mm},
              {"focal_mm", c.rig.focal_mm},
              {"distortion", {c.rig.dist[0], c.rig.dist[1], c.rig.dist[2], c.rig.dist[3], c.rig.dist[4]}},
              {"triangular", c.rig.triangular}}},
            {"read_noise_dn", c.read_noise_dn},
            {"centroid_noise_scale", c.centroid_noise_scale},
            {"camera_calibration_ideal", c.camera_calibration_ideal},
            {"board_views", c.board_views},
            {"instrument_calibration_ideal", c.instrument_calibration_ideal},
            {"pivot_poses", c.pivot_poses},
            {"pivot_spread_deg", c.pivot_spread_deg},
            {"short_drill_mm", c.short_drill_mm},
            {"long_drill_mm", c.long_drill_mm},
            {"mounted_drill_mm", c.mounted_drill_mm},
            {"drill_length_tolerance_mm", c.drill_length_tolerance_mm},
            {"pivot_slip_mm", c.pivot_slip_mm},
            {"template_as_built_mm", c.template_as_built_mm},
            {"drill_bending_mm", c.drill_bending_mm},
            {"voxel_mm", c.voxel_mm},
            {"implant_id", c.implant_id},
            {"canal_trace_error_mm", c.canal_trace_error_mm},
            {"registration", c.registration},
            {"registration_ideal", c.registration_ideal},
            {"touch_error_mm", c.touch_error_mm},
            {"image_fle_scale", c.image_fle_scale},
            {"cbct_blur_mm", c.cbct_blur_mm},
            {"cbct_scatter_hu", c.cbct_scatter_hu},
            {"touch_frames", c.touch_frames},
            {"trace_noise_mm", c.trace_noise_mm},
            {"trace_points_per_tooth", c.trace_points_per_tooth},
            {"trace_outlier_fraction", c.trace_outlier_fraction},
            {"landmark_touch_error_mm", c.landmark_touch_error_mm},
            {"operator_on", c.operator_on},
            {"tremor_mm", c.tremor_mm},
            {"tremor_deg", c.tremor_deg},
            {"jitter_mm", c.jitter_mm},
            {"operator_gain", c.operator_gain},
            {"in_bone_tremor_scale", c.in_bone_tremor_scale},
            {"approach_frames", c.approach_frames},
            {"drill_frames", c.drill_frames},
            {"head_motion_mm", c.head_motion_mm},
            {"head_motion_deg", c.head_motion_deg},
            {"guidance_latency_ms", c.guidance_latency_ms},
            {"blocked_fraction", c.blocked_fraction},
            {"blocked_camera", c.blocked_camera},
            {"hole_points", c.hole_points},
            {"hole_measurement_sigma_mm", c.hole_measurement_sigma_mm},
            {"measure", c.measure},
            {"postop_voxel_mm", c.postop_voxel_mm},
            {"postop_noise_hu", c.postop_noise_hu},
            {"postop_streak_hu", c.postop_streak_hu},
            {"postop_rotation_deg", c.postop_rotation_deg},
            {"postop_shift_mm", c.postop_shift_mm}};
}

Stats statsOf(const std::vector<double>& v) {
    Stats s;
    s.n = static_cast<int>(v.size());
    if (v.empty()) return s;
    double sum = 0;
    for (double x : v) sum += x, s.max = std::max(s.max, x);
    s.mean = sum / s.n;
    double ss = 0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.std = s.n > 1 ? std::sqrt(ss / (s.n - 1)) : 0.0;
    return s;
}

}  // namespace trident::experiment
