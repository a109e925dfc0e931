#include "trident/experiment/experiment.hpp"

#include <chrono>
#include <cmath>
#include <deque>
#include <numbers>
#include <opencv2/core.hpp>
#include <cstdio>
#include <memory>
#include <random>
#include <tuple>

#include "trident/camera/simulated_rig.hpp"
#include "trident/camera_calibration/board_target.hpp"
#include "trident/camera_calibration/calibration.hpp"
#include "trident/deviation/deviation.hpp"
#include "trident/image_simulation/image_simulator.hpp"
#include "trident/image_simulation/scene.hpp"
#include "trident/image_simulation/target_renderer.hpp"
#include "trident/instrument_calibration/axis.hpp"
#include "trident/instrument_calibration/instrument_file.hpp"
#include "trident/instrument_calibration/pivot.hpp"
#include "trident/instrument_calibration/pivot_simulator.hpp"
#include "trident/kernel/paths.hpp"
#include "trident/kernel/session.hpp"
#include "trident/navigation/navigator.hpp"
#include "trident/navigation/session_log.hpp"
#include "trident/phantom/phantom.hpp"
#include "trident/phantom/postop.hpp"
#include "trident/phantom/trace.hpp"
#include "trident/planning/anatomy.hpp"
#include "trident/planning/implant_library.hpp"
#include "trident/planning/plan.hpp"
#include "trident/registration/beads.hpp"
#include "trident/registration/layout.hpp"
#include "trident/tracking/pipeline.hpp"

namespace trident::experiment {

namespace {

namespace ic = instrument_calibration;
using Eigen::Isometry3d;
using Eigen::Vector3d;
constexpr double kDeg = std::numbers::pi / 180.0;

Isometry3d rotationAbout(const Vector3d& centre, const Eigen::Matrix3d& r) {
    Isometry3d m = Isometry3d::Identity();
    m.linear() = r;
    m.translation() = centre - r * centre;
    return m;
}

Eigen::Matrix3d randomRotation(std::mt19937_64& rng, double sigma_deg) {
    std::normal_distribution<double> n01(0.0, 1.0);
    const Vector3d w(n01(rng), n01(rng), n01(rng));
    return Eigen::AngleAxisd(sigma_deg * kDeg * w.norm() / std::sqrt(3.0), w.normalized()).toRotationMatrix();
}

Vector3d randomVector(std::mt19937_64& rng, double sigma) {
    std::normal_distribution<double> n(0.0, sigma);
    return {n(rng), n(rng), n(rng)};
}

// Tool z towards the cameras (world -z), the drill axis along `direction` (world).
Isometry3d handpieceFacing(const Vector3d& tool_axis, const Vector3d& direction, const Vector3d& tip_tool,
                           const Vector3d& tip_world) {
    const Eigen::Matrix3d flip = Eigen::AngleAxisd(std::numbers::pi, Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d r = Eigen::Quaterniond::FromTwoVectors(flip * tool_axis, direction).toRotationMatrix() * flip;
    Isometry3d m = Isometry3d::Identity();
    m.linear() = r;
    m.translation() = tip_world - r * tip_tool;
    return m;
}

// The truth of one trial: where the jaw and its reference template are, and how the head moves.
struct World {
    Isometry3d reference_to_world0 = Isometry3d::Identity();
    Isometry3d reference_to_image = Isometry3d::Identity();  // rigid attachment of the template to the jaw
    double motion_mm = 0, motion_deg = 0, phase = 0;
    Vector3d motion_axis = Vector3d::UnitY();

    Isometry3d referenceToWorld(double t_s) const {
        // Slow breathing-like head movement about the template, ~0.2 Hz.
        const double s = std::sin(2.0 * std::numbers::pi * 0.2 * t_s + phase);
        Isometry3d m = Isometry3d::Identity();
        m.linear() = Eigen::AngleAxisd(motion_deg * kDeg * s, motion_axis).toRotationMatrix();
        m.translation() = motion_mm * s * Vector3d(0.6, 0.8, 0.0);
        return reference_to_world0 * m;
    }
    Isometry3d imageToWorld(double t_s) const { return referenceToWorld(t_s) * reference_to_image.inverse(); }
};

// A template as built: each LED off its designed position by `sigma` per axis (the same templates in every
// trial of a run).
ToolDefinition asBuilt(ToolDefinition tool, double sigma, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    for (auto& m : tool.markers) m += randomVector(rng, sigma);
    return tool;
}

// The frame the tracker fits to a built template (its design fitted to the built LEDs), in the template's
// true frame: the tracker reports the true pose times this.
Isometry3d fittedFrame(const ToolDefinition& design, const ToolDefinition& built) {
    Eigen::Matrix3Xd from(3, static_cast<Eigen::Index>(design.markers.size())), to(3, from.cols());
    for (Eigen::Index i = 0; i < from.cols(); ++i) {
        from.col(i) = design.markers[static_cast<std::size_t>(i)];
        to.col(i) = built.markers[static_cast<std::size_t>(i)];
    }
    return Isometry3d(Eigen::umeyama(from, to, false));
}

class Bench {
public:
    // The scene holds the templates as built; the tracking pipeline knows their design.
    Bench(const ExperimentConfig& c, camera::CameraRig true_rig, camera::CameraRig tracking_rig)
        : sim_(std::move(true_rig), imageSettings(c)),
          pipeline_(std::move(tracking_rig), {image_simulation::defaultHandpiece(), image_simulation::defaultReference()}, {}),
          handpiece_(asBuilt(image_simulation::defaultHandpiece(), c.template_as_built_mm, c.seed * 31 + 1)),
          reference_(asBuilt(image_simulation::defaultReference(), c.template_as_built_mm, c.seed * 31 + 2)),
          handpiece_fit_(fittedFrame(image_simulation::defaultHandpiece(), handpiece_)),
          reference_fit_(fittedFrame(image_simulation::defaultReference(), reference_)) {}

    static image_simulation::ImageSimulatorSettings imageSettings(const ExperimentConfig& c) {
        image_simulation::ImageSimulatorSettings s;
        s.sensor.read_noise_dn = c.read_noise_dn * c.centroid_noise_scale;
        s.seed = c.seed;
        s.spurious.count = 2;
        return s;
    }

    double time() const { return static_cast<double>(index_) / sim_.settings().rate_hz; }
    double rateHz() const { return sim_.settings().rate_hz; }

    // The frames the tracker fits to the built templates, in their true frames (fittedFrame).
    const Isometry3d& handpieceFit() const { return handpiece_fit_; }
    const Isometry3d& referenceFit() const { return reference_fit_; }

    // The mounted drill's true tip, tool frame (the drill as made; trueMountedTip).
    Vector3d handpiece_tip = *image_simulation::defaultHandpiece().tip;

    // Renders the tools at their true poses and tracks them; `hp` or `ref` null = not in the scene.
    TrackingFrame track(const Isometry3d* hp, const Isometry3d* ref, const std::string& blocked = "") {
        std::vector<image_simulation::PlacedTool> placed;
        if (hp) placed.push_back({handpiece_, *hp});
        if (ref) placed.push_back({reference_, *ref});
        image_simulation::Faults faults;
        if (!blocked.empty()) faults.blocked_cameras.insert(blocked);
        const auto rendered = sim_.render(placed, index_++, faults);
        return pipeline_.process(rendered.frames).frame;
    }

private:
    image_simulation::ImageSimulator sim_;
    tracking::TrinocularPipeline pipeline_;
    ToolDefinition handpiece_, reference_;  // as built
    std::uint64_t index_ = 0;
    Isometry3d handpiece_fit_, reference_fit_;  // fittedFrame of each
};

const ToolPose* tool(const TrackingFrame& f, const std::string& name) {
    for (const auto& t : f.tools) {
        if (t.name == name && t.pose && isUsable(t.status)) return &t;
    }
    return nullptr;
}

cv::Mat toMat(const Image& image) {
    return cv::Mat(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.bytes.data())).clone();
}

// Step 1: the rig from rendered chessboard views (or the truth when ideal).
camera::CameraRig calibrateCameras(const ExperimentConfig& c, const camera::CameraRig& truth, config::Json& steps,
                                   const Progress& progress) {
    if (c.camera_calibration_ideal) {
        steps["camera_calibration"] = {{"ideal", true}};
        return truth;
    }
    camera_calibration::BoardSpec board;
    board.cols = 9;
    board.rows = 6;
    board.square_mm = 20.0;
    board.margin_mm = 15.0;
    const auto target = camera_calibration::planarTarget(board);
    image_simulation::PoseSpreadSpec spread;
    spread.depth_min_mm = 650.0;  // where the board still fits in all three views
    spread.depth_max_mm = 1300.0;
    const auto poses = image_simulation::boardPosesForCalibration(truth, target, c.board_views, c.seed + 101, spread);
    image_simulation::TargetLighting light;
    light.read_noise_dn = c.read_noise_dn * c.centroid_noise_scale;
    std::vector<std::map<std::string, cv::Mat>> views;
    for (std::size_t v = 0; v < poses.size(); ++v) {
        if (progress) progress("rendering board views", static_cast<int>(v), static_cast<int>(poses.size()));
        std::map<std::string, cv::Mat> view;
        for (const auto& [name, image] : image_simulation::renderTarget(truth, target, poses[v], c.seed * 7919 + v, light))
            view[name] = toMat(image);
        views.push_back(std::move(view));
    }
    auto cal = camera_calibration::calibrateRig(views, board, progress);
    config::Json cams = config::Json::object();
    for (const auto& cam : cal.rig.cameras) {
        const auto& t = truth.at(cam.name());
        const double focal_err = (cam.K()(0, 0) - t.K()(0, 0)) / t.K()(0, 0) * 100.0;
        const Eigen::Vector3d centre = cam.center(), true_centre = t.center();
        cams[cam.name()] = {{"rms_px", cal.report.camera_rms_px[cam.name()]},
                            {"focal_error_percent", focal_err},
                            {"principal_point_error_px",
                             std::hypot(cam.K()(0, 2) - t.K()(0, 2), cam.K()(1, 2) - t.K()(1, 2))},
                            {"centre_error_mm", (centre - true_centre).norm()}};
    }
    steps["camera_calibration"] = {{"ideal", false},
                                   {"views", c.board_views},
                                   {"ba_rms_px", cal.report.ba_rms_px},
                                   {"dropped_views", cal.report.dropped_views},
                                   {"warnings", cal.report.warnings},
                                   {"cameras", cams}};
    return cal.rig;
}

// The drills as made: each one's true length is its nominal length plus a manufacturing error of
// drill_length_tolerance_mm (sigma). The calibration and the navigator know only the nominal lengths.
struct DrillsAsMade {
    double short_mm = 0.0, long_mm = 0.0, mounted_mm = 0.0;

    static DrillsAsMade of(const ExperimentConfig& c) {
        std::mt19937_64 rng(c.seed * 104729ULL + 3ULL);
        std::normal_distribution<double> error(0.0, 1.0);
        const double t = c.drill_length_tolerance_mm;
        return {c.short_drill_mm + t * error(rng), c.long_drill_mm + t * error(rng), c.mounted_drill_mm + t * error(rng)};
    }
};

// The handpiece's tool definition with the mounted drill as made: its true tip, tool frame.
Vector3d trueMountedTip(const ExperimentConfig& c, const DrillsAsMade& drills) {
    const auto hp = image_simulation::defaultHandpiece();
    return *hp.tip + (drills.mounted_mm - c.mounted_drill_mm) * hp.axis->normalized();
}

// Step 2: endpoint and axis of the handpiece from rendered pivoting (eqs. 9-18), or the truth when ideal.
// Each pivot pose lets the ball slip in the divot by pivot_slip_mm (sigma, per axis).
InstrumentModel calibrateInstrument(const ExperimentConfig& c, const DrillsAsMade& made, Bench& bench,
                                    config::Json& steps, const Progress& progress) {
    const auto hp = image_simulation::defaultHandpiece();
    const Vector3d axis = hp.axis->normalized();
    const Vector3d base = *hp.tip - c.mounted_drill_mm * axis;  // the chuck; drill tips lie along the axis
    const auto tipFor = [&](double length) { return Vector3d(base + length * axis); };
    // The truth in the frame the tracker fits to the built template: what a perfect calibration gives.
    const Isometry3d to_tracked = bench.handpieceFit().inverse();
    InstrumentModel truth;
    truth.name = "handpiece-simulated";
    truth.tool = hp.name;
    truth.tip_mm = to_tracked * tipFor(made.mounted_mm);
    truth.axis = (to_tracked.linear() * axis).normalized();
    truth.drill_model_to_tool = RigidTransform(frames::kDrillModel, hp.name);
    truth.drill_lengths_mm = {made.short_mm, made.long_mm};
    if (c.instrument_calibration_ideal) {
        steps["instrument_calibration"] = {{"ideal", true}};
        return truth;
    }
    std::vector<ic::PivotResult> results;
    config::Json drills = config::Json::array();
    std::mt19937_64 slip_rng(c.seed * 15485863ULL + 5ULL);
    for (const auto& [nominal, length] : {std::pair{c.short_drill_mm, made.short_mm}, std::pair{c.long_drill_mm, made.long_mm}}) {
        ic::PivotSimulation ps;
        ps.tip_mm = tipFor(length);
        ps.pivot_mm = Vector3d(10, 15, 860);
        ps.up = Vector3d(0, -0.3, -1).normalized();
        ps.spread_deg = c.pivot_spread_deg;
        ps.poses = static_cast<std::size_t>(c.pivot_poses);
        ps.noise_position_mm = 0;
        ps.noise_rotation_deg = 0;
        ps.seed = c.seed + static_cast<std::uint64_t>(nominal * 10);
        auto truth_poses = ic::simulatePivot(ps).truth;
        for (auto& pose : truth_poses) pose = Eigen::Translation3d(randomVector(slip_rng, c.pivot_slip_mm)) * pose;
        std::vector<Isometry3d> measured;
        for (std::size_t i = 0; i < truth_poses.size(); ++i) {
            if (progress) progress("pivoting the " + std::to_string(static_cast<int>(nominal)) + " mm ball drill",
                                   static_cast<int>(i), static_cast<int>(truth_poses.size()));
            const auto f = bench.track(&truth_poses[i], nullptr);
            if (const auto* t = tool(f, hp.name)) measured.push_back(t->pose->matrix());
        }
        ic::PivotOptions o;
        o.method = ic::PivotMethod::ROBUST;
        const auto r = ic::calibratePivot(measured, o);
        drills.push_back({{"length_mm", nominal},
                          {"length_as_made_mm", length},
                          {"poses_tracked", measured.size()},
                          {"rms_mm", r.rms_mm},
                          {"rejected", r.samples_rejected},
                          {"tip_error_mm", (r.tip_offset_mm - to_tracked * ps.tip_mm).norm()}});
        results.push_back(r);
    }
    const auto axis_cal = ic::calibrateAxis(results[0], c.short_drill_mm, results[1], c.long_drill_mm);
    auto model = ic::makeInstrumentModel(truth.name, hp.name, axis_cal, nullptr, c.mounted_drill_mm);
    steps["instrument_calibration"] = {
        {"ideal", false},
        {"drills", drills},
        {"mounted_length_as_made_mm", made.mounted_mm},
        {"tip_error_mm", (model.tip_mm - truth.tip_mm).norm()},
        {"axis_error_deg", std::acos(std::clamp(model.axis.normalized().dot(truth.axis), -1.0, 1.0)) / kDeg},
        {"length_mismatch_mm", axis_cal.length_mismatch_mm}};
    return model;
}

Vector3d tipWorld(const Isometry3d& pose, const Vector3d& tip) { return pose * tip; }

// The calibrated tip held on `at_image` (true image frame) + `touch_error` for touch_frames tracked frames while
// the head moves: each frame the tip relative to the tracked reference template, composed as the navigator
// composes it (the poses with their frames, the tip in the tool's frame). Frames without both tools are skipped.
std::vector<Vector3d> touchPoint(const ExperimentConfig& c, Bench& bench, const World& world,
                                 const InstrumentModel& instrument, const Vector3d& at_image,
                                 const Vector3d& touch_error, std::mt19937_64& rng) {
    const auto hp_def = image_simulation::defaultHandpiece();
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Vector3d> samples;
    for (int f = 0; f < c.touch_frames; ++f) {
        const double t = bench.time();
        const Isometry3d ref = world.referenceToWorld(t);
        const Vector3d at = world.imageToWorld(t) * at_image + touch_error;
        const Isometry3d hp = handpieceFacing(hp_def.axis->normalized(),
                                              (Vector3d(0, 0.3, 1) + 0.2 * Vector3d(u(rng), u(rng), 0)).normalized(),
                                              bench.handpiece_tip, at);
        const auto frame = bench.track(&hp, &ref);
        const auto* h = tool(frame, hp_def.name);
        const auto* r = tool(frame, "reference");
        if (!h || !r) continue;
        const RigidTransform tool_to_reference = navigation::instrumentToReference(*r->pose, *h->pose, "reference");
        samples.push_back((tool_to_reference * FramedPoint{hp_def.name, instrument.tip_mm}).p);
    }
    return samples;
}

Vector3d meanOf(const std::vector<Vector3d>& v) {
    Vector3d sum = Vector3d::Zero();
    for (const auto& p : v) sum += p;
    return sum / static_cast<double>(v.size());
}

struct TrialRegistration {
    RegistrationResult result;
    double tracker_noise_mm = 0;  // trace: the per-frame tip noise (per axis) measured on the landmark touches
};

// Fiducial registration: every bead touched in the layout's order, paired with the beads found in the CBCT.
TrialRegistration registerByFiducials(const ExperimentConfig& c, Bench& bench, const World& world,
                                      const InstrumentModel& instrument, const std::vector<Vector3d>& true_fiducials,
                                      const std::vector<Vector3d>& found_fiducials, const ImplantPlan& plan,
                                      RegistrationMethod& method, const kernel::PatientRoles* roles, int trial,
                                      std::mt19937_64& rng, const Progress& progress) {
    RegistrationInput in;
    in.ordered = true;  // the operator touches the beads in the layout's order
    in.limits = roles->registrationLimits();
    for (std::size_t k = 0; k < true_fiducials.size(); ++k) {
        if (progress) progress("trial " + std::to_string(trial + 1) + ": touching fiducials", static_cast<int>(k),
                               static_cast<int>(true_fiducials.size()));
        const Vector3d touch_error = randomVector(rng, c.touch_error_mm);
        const auto samples = touchPoint(c, bench, world, instrument, true_fiducials[k], touch_error, rng);
        if (samples.empty()) continue;
        in.fixed.push_back({frames::kImage, found_fiducials[k]});
        in.moving.push_back({frames::kReference, meanOf(samples)});
    }
    in.targets = {{frames::kImage, plan.entry_mm}, {frames::kImage, plan.apex_mm}};
    return {method.registerPoints(in), 0.0};
}

// Trace registration. The three cusp-tip landmarks (picked in the CBCT at their true image positions) are
// touched through the tracker bench like the fiducials. The trace itself (hundreds of points, one frame
// each) is not rendered: each point of the held-out generator (phantom::simulateTrace: the tip on the
// analytic crowns with trace_noise_mm, in the true reference frame) is measured through the calibrated
// instrument (the true handpiece pose that puts the true tip there, as the tracker would report it for the
// built template, the calibrated tip read off it), plus
// Gaussian noise of the per-frame tip noise measured on the landmark touches.
TrialRegistration registerByTrace(const ExperimentConfig& c, Bench& bench, const World& world,
                                  const InstrumentModel& instrument, const phantom::Phantom& ph,
                                  const ImplantPlan& plan, RegistrationMethod& method, const kernel::PatientRoles* roles,
                                  int trial, std::mt19937_64& rng, const Progress& progress) {
    phantom::TraceSimulationOptions to;
    to.points_per_tooth = c.trace_points_per_tooth;
    to.noise_mm = c.trace_noise_mm;
    to.outlier_fraction = c.trace_outlier_fraction;
    to.landmark_noise_mm = 0.0;  // the landmarks are touched through the bench below
    to.seed = c.seed * 7877ULL + static_cast<std::uint64_t>(trial);
    to.reference_to_image = world.reference_to_image;
    const auto trace = phantom::simulateTrace(ph.truth, to);

    RegistrationInput in;
    in.limits = roles->registrationLimits();
    in.ordered = true;
    double ss = 0;
    int dof = 0;
    for (std::size_t k = 0; k < trace.landmarks_image.size(); ++k) {
        if (progress) progress("trial " + std::to_string(trial + 1) + ": touching landmarks", static_cast<int>(k),
                               static_cast<int>(trace.landmarks_image.size()));
        const Vector3d touch_error = randomVector(rng, c.landmark_touch_error_mm);
        const auto samples = touchPoint(c, bench, world, instrument, trace.landmarks_image[k], touch_error, rng);
        if (samples.empty()) continue;
        const Vector3d mean = meanOf(samples);
        for (const auto& p : samples) ss += (p - mean).squaredNorm();
        dof += 3 * (static_cast<int>(samples.size()) - 1);
        in.fixed.push_back({frames::kImage, trace.landmarks_image[k]});
        in.moving.push_back({frames::kReference, mean});
    }
    const double tracker_noise = dof > 0 ? std::sqrt(ss / dof) : 0.0;

    if (progress) progress("trial " + std::to_string(trial + 1) + ": tracing the teeth", 0, 1);
    const auto hp_def = image_simulation::defaultHandpiece();
    const Isometry3d ref = world.referenceToWorld(bench.time());
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (const auto& p : trace.points_reference) {
        const Isometry3d hp = handpieceFacing(hp_def.axis->normalized(),
                                              (Vector3d(0, 0.3, 1) + 0.2 * Vector3d(u(rng), u(rng), 0)).normalized(),
                                              bench.handpiece_tip, ref * p);
        // As the tracker reads it: both poses in the frames it fits to the built templates.
        const Vector3d read = (ref * bench.referenceFit()).inverse() * (hp * bench.handpieceFit()) * instrument.tip_mm;
        in.trace.push_back({frames::kReference, read + randomVector(rng, tracker_noise)});
    }
    in.volume = &ph.volume;
    in.targets = {{frames::kImage, plan.entry_mm}, {frames::kImage, plan.apex_mm}};
    return {method.registerPoints(in), tracker_noise};
}

config::Json registrationStep(const ExperimentConfig& c, const std::string& plugin) {
    if (c.registration_ideal) return {{"method", "ideal"}, {"note", "the true reference -> image transform"}};
    if (c.registration == "fiducial") {
        return {{"method", "fiducial"},
                {"plugin", plugin},
                {"input_kind", "points"},
                {"touches", "every bead of the U-tube touched with the calibrated tip, each tracked for touch_frames "
                            "rendered frames"}};
    }
    const phantom::TraceSimulationOptions defaults;
    return {{"method", "trace"},
            {"plugin", plugin},
            {"input_kind", "trace"},
            {"teeth", defaults.teeth},
            {"points_per_tooth", c.trace_points_per_tooth},
            {"landmark_teeth", defaults.landmark_teeth},
            {"landmarks", "cusp tips picked in the CBCT at their true positions, touched with the calibrated tip "
                          "(landmark_touch_error_mm), each tracked for touch_frames rendered frames"},
            {"trace_points", "not rendered: phantom::simulateTrace's points (trace_noise_mm on the analytic crowns, "
                             "true reference frame) read through the calibrated tip of the handpiece pose that puts "
                             "the true tip there, plus Gaussian noise of the per-frame tip noise measured on the "
                             "landmark touches (tracker_noise_mm per trial)"}};
}

// The post-op CBCT of the drilled phantom (the implant along the true path: `actual_entry` -> `actual_apex`,
// pre-op image frame), repositioned in the scanner, and the site's evaluator's deviations from it. The
// repositioning comes from its own seed, so the trial's drilling does not depend on `measure`.
TrialOutcome::Measured measurePostop(const ExperimentConfig& c, const phantom::PhantomOptions& preop_options,
                                     const Volume& preop, const ImplantPlan& plan, double diameter_mm,
                                     const Vector3d& actual_entry, const Vector3d& actual_apex,
                                     PostopEvaluator& evaluator, int trial) {
    const auto started = std::chrono::steady_clock::now();
    TrialOutcome::Measured m;
    std::mt19937_64 rng(c.seed * 2654435761ULL + 17ULL * static_cast<std::uint64_t>(trial) + 5ULL);
    std::normal_distribution<double> n01(0.0, 1.0);
    const Vector3d axis = Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
    const Vector3d shift = Vector3d(n01(rng), n01(rng), n01(rng)).normalized() * c.postop_shift_mm;
    phantom::PostopOptions o;
    o.seed = c.seed * 1009ULL + static_cast<std::uint64_t>(trial);
    o.voxel_mm = c.postop_voxel_mm;
    o.noise_hu = c.postop_noise_hu;
    o.streak_hu = c.postop_streak_hu;
    o.postop_to_preop = Eigen::Translation3d(shift) * Eigen::AngleAxisd(c.postop_rotation_deg * kDeg, axis);
    // The small field of view centred on the implant region, 2 mm off at random.
    const Vector3d centre = 0.5 * (plan.entry_mm + plan.apex_mm) + 2.0 * Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
    o.fov_centre_mm = o.postop_to_preop.inverse() * centre;
    if ((actual_apex - actual_entry).norm() < 0.5) {
        m.refusal = "NO_HOLE";
        m.message = "the drilled path is shorter than 0.5 mm: there is no implant to scan";
        return m;
    }
    const auto postop = phantom::generatePostopPhantom(preop_options, {actual_entry, actual_apex, diameter_mm}, o);
    const auto e = evaluator.evaluate(preop, postop.volume, plan, {});
    m.accepted = e.accepted;
    m.refusal = e.refusal;
    m.message = e.message;
    m.entry_mm = e.entry_mm;
    m.exit_mm = e.exit_mm;
    m.angle_deg = e.angle_deg;
    m.depth_mm = e.depth_mm;
    if (e.accepted) {
        const auto& truth = postop.truth;
        const Isometry3d& found = e.postop_to_preop.matrix();
        m.registration_error_mm = std::max((found * truth.entry_postop_mm - truth.entry_preop_mm).norm(),
                                           (found * truth.apex_postop_mm - truth.apex_preop_mm).norm());
        m.entry_error_mm = (e.actual_entry_mm - truth.entry_preop_mm).norm();
        m.apex_error_mm = (e.actual_apex_mm - truth.apex_preop_mm).norm();
    }
    m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return m;
}

ExperimentResult::Measurement summariseMeasurement(const std::vector<TrialOutcome>& trials) {
    std::vector<double> entry, exit, angle, entry_error, exit_error, angle_error;
    ExperimentResult::Measurement s;
    for (const auto& t : trials) {
        if (!t.measured || !t.measured->accepted) {
            ++s.refused;
            continue;
        }
        entry.push_back(t.measured->entry_mm);
        exit.push_back(t.measured->exit_mm);
        angle.push_back(t.measured->angle_deg);
        entry_error.push_back(std::abs(t.measured->entry_mm - t.entry_mm));
        exit_error.push_back(std::abs(t.measured->exit_mm - t.exit_mm));
        angle_error.push_back(std::abs(t.measured->angle_deg - t.angle_deg));
    }
    s.entry = statsOf(entry);
    s.exit = statsOf(exit);
    s.angle = statsOf(angle);
    s.entry_error = statsOf(entry_error);
    s.exit_error = statsOf(exit_error);
    s.angle_error = statsOf(angle_error);
    return s;
}

}  // namespace

ExperimentResult runExperiment(const ExperimentConfig& c, const Progress& progress,
                               const std::filesystem::path& log_dir, const kernel::PatientRoles* roles) {
    const auto started = std::chrono::steady_clock::now();
    std::unique_ptr<kernel::Session> own_session;
    if (!roles) {
        own_session = std::make_unique<kernel::Session>(kernel::defaultSite());
        roles = &own_session->roles();
    }
    ExperimentResult result;
    result.config = c;
    result.steps = config::Json::object();
    // The site's plugins first, so that a site without them fails before the rendering starts: the first
    // registration method of the input kind the experiment's registration needs, the post-op evaluator.
    std::string registration_plugin = "(none: ideal)";
    std::shared_ptr<RegistrationMethod> registration_method;
    if (!c.registration_ideal) {
        registration_plugin = roles->registrationMethodFor(c.registration == "trace" ? "trace" : "points",
                                                           "experiment: registration \"" + c.registration + "\"");
        registration_method = roles->registration(registration_plugin);
    }
    std::shared_ptr<PostopEvaluator> evaluator;
    if (c.measure == "postop_ct") evaluator = roles->postopEvaluator();

    const camera::CameraRig true_rig = camera::makeSimulatedRig(c.rig);
    const camera::CameraRig rig = calibrateCameras(c, true_rig, result.steps, progress);
    Bench bench(c, true_rig, rig);
    const DrillsAsMade drills_made = DrillsAsMade::of(c);
    const InstrumentModel instrument = calibrateInstrument(c, drills_made, bench, result.steps, progress);
    const auto hp_def = image_simulation::defaultHandpiece();
    bench.handpiece_tip = trueMountedTip(c, drills_made);
    const Vector3d true_tip = bench.handpiece_tip;
    const Vector3d true_axis = hp_def.axis->normalized();

    // Step 3: the CBCT phantom, its fiducials found in the volume, the plan at site 46.
    if (progress) progress("generating the CBCT phantom", 0, 1);
    phantom::PhantomOptions po;
    po.seed = c.seed;
    po.voxel_mm = c.voxel_mm;
    po.noise_hu *= c.image_fle_scale;
    po.blur_mm = c.cbct_blur_mm;
    po.scatter_hu = c.cbct_scatter_hu;
    const auto ph = phantom::generateJawPhantom(po);
    const auto& truth = ph.truth;
    const auto resources = kernel::resourceDir();
    const auto layout = registration::loadFiducialLayout(resources / "fiducials" / "u_tube.json");
    registration::BeadDetectionOptions bo;
    bo.bead_diameter_mm = layout.bead_diameter_mm;
    const auto detected = registration::detectBeads(ph.volume, bo);
    const auto ordered = registration::orderBeads(detected.beads, layout);
    double fle_sum = 0, fle_max = 0;
    for (std::size_t k = 0; k < ordered.centers_mm.size(); ++k) {
        const double e = (ordered.centers_mm[k] - truth.fiducials_mm[k]).norm();
        fle_sum += e * e;
        fle_max = std::max(fle_max, e);
    }
    result.steps["fiducials"] = {{"found", detected.beads.size()},
                                 {"expected", truth.fiducials_mm.size()},
                                 {"image_fle_rms_mm", std::sqrt(fle_sum / ordered.centers_mm.size())},
                                 {"image_fle_max_mm", fle_max}};
    const auto library = planning::loadImplantLibrary(resources / "implants" / "library.json");
    const auto& implant = planning::findImplant(library, c.implant_id);
    const Vector3d entry = truth.site46_crest_mm;
    const auto unchecked = planning::makePlan(ph.volume, implant, entry, entry + implant.spec.length_mm * truth.site46_axis);
    // The canal as traced in the CBCT: the plan check and the nerve alarm see this one, never the truth.
    std::mt19937_64 canal_rng(c.seed * 7919ULL + 17ULL);
    const Vector3d canal_offset = randomVector(canal_rng, c.canal_trace_error_mm);
    std::vector<Vector3d> traced_canal;
    double canal_sq = 0.0;
    for (const auto& p : truth.canal_path_mm) {
        traced_canal.push_back(p + canal_offset + randomVector(canal_rng, c.canal_trace_error_mm));
        canal_sq += (traced_canal.back() - p).squaredNorm();
    }
    planning::Anatomy anatomy;
    anatomy.nerve_canal_mm = traced_canal;
    anatomy.nerve_canal_radius_mm = truth.canal_radius_mm;
    for (const auto& t : truth.teeth) anatomy.teeth.push_back({t.fdi, t.crown_mm, t.apex_mm, t.radius_mm});
    const auto checked = [&](const planning::Anatomy& a) {
        return roles->planner(config::Json{{"anatomy", planning::anatomyToJson(a)}}.dump())->check(ph.volume, unchecked);
    };
    const auto plan = checked(anatomy);
    // The same check against the true canal, for the report: what the tracing error hid or invented.
    planning::Anatomy true_anatomy = anatomy;
    true_anatomy.nerve_canal_mm = truth.canal_path_mm;
    std::optional<double> true_nerve_mm;
    for (const auto& f : checked(true_anatomy).findings) {
        if (f.name == "nerve_distance") true_nerve_mm = f.value;
    }
    config::Json findings = config::Json::array();
    for (const auto& f : plan.findings)
        findings.push_back({{"name", f.name}, {"severity", f.severity}, {"message", f.message}, {"value", f.value}});
    result.steps["plan"] = {{"implant", implant.spec.id},
                            {"diameter_mm", implant.spec.diameter_mm},
                            {"length_mm", implant.spec.length_mm},
                            {"entry_mm", {plan.entry_mm.x(), plan.entry_mm.y(), plan.entry_mm.z()}},
                            {"apex_mm", {plan.apex_mm.x(), plan.apex_mm.y(), plan.apex_mm.z()}},
                            {"findings", findings},
                            {"canal_trace_rms_mm", traced_canal.empty() ? 0.0 : std::sqrt(canal_sq / traced_canal.size())},
                            {"nerve_distance_true_mm", true_nerve_mm ? config::Json(*true_nerve_mm) : config::Json(nullptr)}};
    result.steps["registration"] = registrationStep(c, registration_plugin);
    const navigation::PlannedAxis planned{plan.entry_mm, plan.apex_mm};
    const Vector3d plan_dir = planned.direction();

    std::vector<double> entries, exits, angles, depths;
    for (int trial = 0; trial < c.trials; ++trial) {
        std::mt19937_64 rng(c.seed * 1000003ULL + static_cast<std::uint64_t>(trial));
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        // The jaw in the working volume: site 46 ~870 mm in front of the middle camera, the planned axis
        // pointing away from the cameras and down, varied per trial.
        World world;
        const Vector3d site_world(20 * u(rng), 30 + 15 * u(rng), 870 + 30 * u(rng));
        const Vector3d dir_world = (Vector3d(0.1, 0.35, 1.0) + 0.1 * Vector3d(u(rng), u(rng), 0)).normalized();
        Isometry3d image_to_world = Isometry3d::Identity();
        image_to_world.linear() = Eigen::Quaterniond::FromTwoVectors(plan_dir, dir_world).toRotationMatrix();
        image_to_world.linear() = Eigen::AngleAxisd(0.5 * u(rng), dir_world).toRotationMatrix() * image_to_world.linear();
        image_to_world.translation() = site_world - image_to_world.linear() * plan.entry_mm;
        world.reference_to_world0 = Isometry3d::Identity();
        world.reference_to_world0.linear() = Eigen::AngleAxisd(std::numbers::pi, Vector3d::UnitX()).toRotationMatrix();
        world.reference_to_world0.translation() = site_world + Vector3d(-70, -20, -30);
        world.reference_to_image = image_to_world.inverse() * world.reference_to_world0;
        world.motion_mm = c.head_motion_mm;
        world.motion_deg = c.head_motion_deg;
        world.phase = std::numbers::pi * u(rng);
        world.motion_axis = Vector3d(u(rng), u(rng), u(rng)).normalized();

        TrialOutcome out;
        out.index = trial;
        // Step 4: the registration the site's method computes from tracked touches (or the truth when ideal).
        RigidTransform reference_to_image(frames::kReference, frames::kImage, world.reference_to_image);
        if (!c.registration_ideal) {
            const auto reg_started = std::chrono::steady_clock::now();
            const TrialRegistration tr =
                c.registration == "trace"
                    ? registerByTrace(c, bench, world, instrument, ph, plan, *registration_method, roles, trial, rng, progress)
                    : registerByFiducials(c, bench, world, instrument, truth.fiducials_mm, ordered.centers_mm, plan,
                                          *registration_method, roles, trial, rng, progress);
            const auto& reg = tr.result;
            if (!reg.accepted) {
                throw Error("trial " + std::to_string(trial + 1) + ": the " + c.registration + " registration (" +
                            registration_plugin + ") was refused" + (reg.refusal.empty() ? "" : " (" + reg.refusal + ")") +
                            ": " + reg.message);
            }
            reference_to_image = reg.moving_to_fixed;
            out.registration = c.registration;
            out.registration_fre_mm = reg.fre_rms_mm;
            out.predicted_tre_mm = reg.predicted_tre_mm.empty() ? 0.0 : reg.predicted_tre_mm.back();
            out.surface_rms_mm = reg.surface_rms_mm;
            out.points_used = reg.points_used;
            out.points_rejected = reg.points_rejected;
            out.tracker_noise_mm = tr.tracker_noise_mm;
            out.registration_seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - reg_started).count();
        }
        out.true_tre_mm =
            (reference_to_image.matrix() * (world.reference_to_image.inverse() * plan.apex_mm) - plan.apex_mm).norm();

        // Step 5: the operator drills following only the guidance.
        navigation::NavigatorOptions no;
        no.instrument_tool = hp_def.name;
        no.reference_tool = "reference";
        no.nerve_canal_mm = traced_canal;  // the canal as traced in the plan
        no.nerve_canal_radius_mm = truth.canal_radius_mm;
        no.implant_radius_mm = implant.spec.diameter_mm / 2.0;
        navigation::Navigator nav(instrument, reference_to_image, planned, no);
        std::unique_ptr<navigation::SessionLogWriter> log;
        if (!log_dir.empty()) {
            char name[32];
            std::snprintf(name, sizeof name, "trial_%02d.jsonl", trial + 1);
            log = std::make_unique<navigation::SessionLogWriter>(log_dir / name, nav);
        }
        Isometry3d hp = handpieceFacing(true_axis, (dir_world + Vector3d(0.08 * u(rng), 0.08 * u(rng), 0)).normalized(),
                                        true_tip,
                                        world.imageToWorld(bench.time()) *
                                            (plan.entry_mm - 2.0 * plan_dir + randomVector(rng, 1.0)));
        const double length = planned.length();
        double commanded = 0.0;
        bool drilling = false, done = false;
        std::vector<Vector3d> hole;  // true tip positions while drilling, true image frame
        const int max_frames = c.approach_frames + 2 * c.drill_frames;
        std::uniform_real_distribution<double> u01(0.0, 1.0);
        Isometry3d last_image_to_world = world.imageToWorld(bench.time());
        // The drill's bending: a full-depth deflection across the axis (tool frame), in proportion to the depth.
        const Vector3d bend_dir = [&] {
            const Vector3d r = randomVector(rng, 1.0);
            const Vector3d across = r - r.dot(true_axis) * true_axis;
            return across.norm() > 1e-9 ? Vector3d(across.normalized()) : Vector3d(true_axis.unitOrthogonal());
        }();
        const double bend_full_mm = std::abs(std::normal_distribution<double>(0.0, 1.0)(rng)) * c.drill_bending_mm;
        // The operator acts on what the screen shows, which is `lag` frames older than the frame just taken.
        const auto lag = static_cast<std::size_t>(std::lround(c.guidance_latency_ms / 1000.0 * bench.rateHz()));
        std::deque<std::pair<navigation::NavigationFrame, TrackingFrame>> screen;
        for (int frame_no = 0; frame_no < max_frames && !done; ++frame_no) {
            if (frame_no == c.approach_frames) drilling = true;
            const double t = bench.time();
            // Once in its own hole the drill is carried along by the jaw's movement.
            const Isometry3d image_to_world_now = world.imageToWorld(t);
            if (drilling && commanded > 1.0) hp = image_to_world_now * last_image_to_world.inverse() * hp;
            last_image_to_world = image_to_world_now;
            const Isometry3d ref = world.referenceToWorld(t);
            const bool blocked = drilling && c.blocked_fraction > 0 && u01(rng) < c.blocked_fraction;
            const auto frame = bench.track(&hp, &ref, blocked ? c.blocked_camera : "");
            const auto nf = nav.update(frame);
            if (log) log->writeFrame(frame, nf, 0.0);
            ++out.frames;
            out.blocked_frames += blocked;
            if (nf.state == navigation::GuidanceState::DEGRADED) ++out.degraded_frames;
            if (nf.state == navigation::GuidanceState::INVALID) ++out.invalid_frames;
            if (drilling) {
                const Vector3d bent_tip = true_tip + bend_full_mm * std::min(1.0, commanded / length) * bend_dir;
                hole.push_back(world.imageToWorld(t).inverse() * tipWorld(hp, bent_tip));
            }
            screen.emplace_back(nf, frame);
            std::optional<std::pair<navigation::NavigationFrame, TrackingFrame>> shown;
            if (screen.size() > lag) {
                shown = std::move(screen.front());
                screen.pop_front();
            }
            if (shown && shown->first.state != navigation::GuidanceState::INVALID && shown->first.guidance) {
                const auto& g = *shown->first.guidance;
                if (drilling) {
                    if (g.depth_to_apex_mm <= 0.02) {
                        done = true;
                        break;
                    }
                    commanded = std::min(length, commanded + length / c.drill_frames);
                }
                // What the display shows, mapped to the hand through the tracked reference and the registration.
                const auto* r = tool(shown->second, "reference");
                const Isometry3d shown_to_world = (*r->pose * reference_to_image.inverse()).matrix();  // image -> tracker
                const Vector3d target = plan.entry_mm + commanded * plan_dir;
                const double gain = c.operator_gain;
                const Vector3d move = shown_to_world.linear() * (target - g.tip_mm) * gain;
                const Eigen::Quaterniond align = Eigen::Quaterniond::FromTwoVectors(g.axis, plan_dir);
                const Eigen::AngleAxisd aa(align);
                const Eigen::Matrix3d turn =
                    shown_to_world.linear() * Eigen::AngleAxisd(aa.angle() * gain, aa.axis()).toRotationMatrix() *
                    shown_to_world.linear().transpose();
                const Vector3d pivot = shown_to_world * g.tip_mm;
                hp = Eigen::Translation3d(move) * rotationAbout(pivot, turn) * hp;
            }
            if (c.operator_on) {
                // Tremor and drill jitter; once the drill runs in its own hole (past 1 mm), the bone passes on
                // only part of the lateral motion and of the tilt.
                const bool in_bone = drilling && commanded > 1.0;
                const double lateral = in_bone ? c.in_bone_tremor_scale : 1.0;
                const Vector3d tip_now = tipWorld(hp, true_tip);
                const Vector3d axis_now = hp.linear() * true_axis;
                Vector3d shake = randomVector(rng, c.tremor_mm) + randomVector(rng, c.jitter_mm);
                const double along = shake.dot(axis_now);
                shake = along * axis_now + lateral * (shake - along * axis_now);
                hp = Eigen::Translation3d(shake) * rotationAbout(tip_now, randomRotation(rng, lateral * c.tremor_deg)) * hp;
            }
        }
        out.completed = done;

        // Step 6: the hole made by the true tool; its axis measured from points with measurement noise.
        std::vector<Vector3d> measured;
        for (int i = 0; i < c.hole_points && !hole.empty(); ++i) {
            const auto idx = static_cast<std::size_t>(std::lround(
                static_cast<double>(i) * static_cast<double>(hole.size() - 1) / std::max(1, c.hole_points - 1)));
            measured.push_back(hole[idx] + randomVector(rng, c.hole_measurement_sigma_mm));
        }
        const auto [actual_entry, actual_apex] = deviation::boreholeEndpoints(measured, plan.entry_mm, plan.apex_mm);
        // Step 7: deviations against the plan in the true image frame.
        const auto d = deviation::computeDeviation(plan.entry_mm, plan.apex_mm, actual_entry, actual_apex);
        out.planned_entry = plan.entry_mm;
        out.planned_apex = plan.apex_mm;
        out.actual_entry = actual_entry;
        out.actual_apex = actual_apex;
        out.entry_mm = d.entry_mm;
        out.exit_mm = d.exit_mm;
        out.angle_deg = d.angle_deg;
        out.depth_mm = d.depth_mm;
        out.lateral_exit_mm = d.lateral_exit_mm;
        entries.push_back(d.entry_mm);
        exits.push_back(d.exit_mm);
        angles.push_back(d.angle_deg);
        depths.push_back(std::abs(d.depth_mm));
        // Step 8 (measure == "postop_ct"): the same deviations as the paper measured them, from a post-op CBCT
        // of the phantom with the implant along the true path, through the site's post-op evaluator.
        if (evaluator) {
            if (progress) progress("trial " + std::to_string(trial + 1) + ": post-op CBCT", 0, 1);
            out.measured = measurePostop(c, po, ph.volume, plan, implant.spec.diameter_mm, actual_entry, actual_apex,
                                         *evaluator, trial);
        }
        result.trials.push_back(out);
        if (progress) progress("trials", trial + 1, c.trials);
    }
    result.entry = statsOf(entries);
    result.exit = statsOf(exits);
    result.angle = statsOf(angles);
    result.depth = statsOf(depths);
    if (evaluator) result.measurement = summariseMeasurement(result.trials);
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
}

std::vector<BudgetLine> runBudget(const ExperimentConfig& c, const Progress& progress,
                                  const std::filesystem::path& log_dir, const kernel::PatientRoles* roles) {
    std::vector<std::pair<std::string, ExperimentConfig>> lines;
    lines.push_back({"all sources", c});
    // One line per source: the configuration with that source switched off.
    const auto without = [&](const char* name, const auto& switch_off) {
        auto v = c;
        switch_off(v);
        lines.push_back({name, v});
    };
    without("camera calibration ideal", [](ExperimentConfig& v) { v.camera_calibration_ideal = true; });
    without("instrument calibration ideal", [](ExperimentConfig& v) { v.instrument_calibration_ideal = true; });
    without("registration ideal", [](ExperimentConfig& v) { v.registration_ideal = true; });
    without("tracking noise off", [](ExperimentConfig& v) { v.centroid_noise_scale = 0.0; });
    without("operator off", [](ExperimentConfig& v) { v.operator_on = false; });
    without("guidance latency off", [](ExperimentConfig& v) { v.guidance_latency_ms = 0.0; });
    without("templates as designed", [](ExperimentConfig& v) { v.template_as_built_mm = 0.0; });
    without("drill straight", [](ExperimentConfig& v) { v.drill_bending_mm = 0.0; });
    std::vector<BudgetLine> out;
    for (std::size_t i = 1; i < lines.size(); ++i) lines[i].second.measure = "true_path";
    for (const auto& [name, config] : lines) {
        const auto stage = [&, name = name](const std::string& s, int done, int total) {
            if (progress) progress(name + ": " + s, done, total);
        };
        // Only the full run's logs are kept.
        out.push_back({name, runExperiment(config, stage, out.empty() ? log_dir : std::filesystem::path{}, roles)});
    }
    return out;
}

}  // namespace trident::experiment
