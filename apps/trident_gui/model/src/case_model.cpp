#include "trident/gui/case_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "trident/instrument_calibration/instrument_file.hpp"
#include "trident/instrument_calibration/result_json.hpp"
#include "trident/instrument_calibration/rotation_spread.hpp"
#include "trident/kernel/paths.hpp"
#include "trident/planning/plan.hpp"
#include "trident/planning/plan_file.hpp"
#include "trident/registration/beads.hpp"
#include "trident/registration/layout.hpp"
#include "trident/registration/result_json.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::gui {

namespace {

namespace ic = instrument_calibration;
using navigation::Step;

config::Json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d vecOf(const config::Json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

config::Json matrixJson(const Eigen::Matrix4d& m) {
    config::Json a = config::Json::array();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) a.push_back(m(r, c));
    return a;
}

Eigen::Matrix4d matrixOf(const config::Json& j) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m(r, c) = j.at(static_cast<std::size_t>(r * 4 + c)).get<double>();
    return m;
}

ic::PivotOptions pivotOptions() {
    ic::PivotOptions o;
    o.method = ic::PivotMethod::ROBUST;
    o.min_rotation_spread_deg = 15.0;
    o.min_samples = 60;
    return o;
}

}  // namespace

CaseModel::CaseModel(const std::filesystem::path& folder, const kernel::PatientRoles* roles)
    : own_session_(roles ? nullptr : std::make_unique<kernel::Session>(kernel::defaultSite())),
      roles_(roles ? roles : &own_session_->roles()),
      workflow_(navigation::CaseWorkflow::open(folder)),
      library_(planning::loadImplantLibrary(planning::defaultImplantLibraryPath())) {
    const auto methods = registrationMethods();
    method_ = methods.empty() ? roles_->defaultRegistrationMethod() : methods.front();
}

dicom::FolderScan CaseModel::scanFolder(const std::filesystem::path& dir) {
    std::error_code ec;
    if (!std::filesystem::exists(dir, ec)) throw ConfigError(dir.string(), "no such file or folder");
    auto scan = dicom::scan(dir);
    if (scan.series.empty()) {
        throw ConfigError(dir.string(), "no DICOM image series found (" + std::to_string(scan.skipped.size()) +
                                            " files skipped as not DICOM images)");
    }
    return scan;
}

void CaseModel::loadImage(const std::filesystem::path& dicom_dir, const std::string& series_uid) {
    ImageState s;
    s.dicom_dir = dicom_dir;
    const auto scan = scanFolder(dicom_dir);
    const dicom::SeriesInfo* chosen = &scan.series.front();
    for (const auto& info : scan.series) {
        if (info.series_uid == series_uid) chosen = &info;
    }
    if (!chosen->refusal.empty()) throw ConfigError(dicom_dir.string(), "series refused: " + chosen->refusal);
    s.series = *chosen;
    const config::Json volume_params{{"series_uid", chosen->series_uid}};
    auto volume = std::make_shared<Volume>(roles_->volumeSource(volume_params.dump())->load(dicom_dir));
    s.warnings = volume->warnings;
    for (const auto& f : scan.skipped) s.warnings.push_back("skipped " + f.file.filename().string() + ": " + f.reason);
    // Fiducial beads of the U-type tube, ordered by the layout.
    const auto layout = registration::loadFiducialLayout(kernel::resourceDir() / "fiducials" / "u_tube.json");
    registration::BeadDetectionOptions bo;
    bo.bead_diameter_mm = layout.bead_diameter_mm;
    const auto detected = registration::detectBeads(*volume, bo);
    s.beads_found = detected.beads.size();
    if (detected.beads.size() >= 3) {
        try {
            const auto ordered = registration::orderBeads(detected.beads, layout);
            s.fiducials_mm = ordered.centers_mm;
            for (const auto& w : ordered.warnings) s.warnings.push_back("fiducials: " + w);
        } catch (const std::exception& e) {
            s.warnings.push_back(std::string("fiducials: ") + e.what());
        }
    } else {
        s.warnings.push_back("fiducials: found " + std::to_string(detected.beads.size()) +
                             " beads in the volume; registration needs at least 3");
    }
    // A phantom's ground truth beside its DICOM folder gives the traced anatomy (nerve canal, teeth).
    const auto truth_file = dicom_dir.parent_path() / "truth.json";
    if (std::filesystem::exists(truth_file)) {
        try {
            s.truth = phantom::readTruthFile(truth_file);
            s.anatomy.nerve_canal_mm = s.truth->canal_path_mm;
            s.anatomy.nerve_canal_radius_mm = s.truth->canal_radius_mm;
            for (const auto& t : s.truth->teeth) s.anatomy.teeth.push_back({t.fdi, t.crown_mm, t.apex_mm, t.radius_mm});
        } catch (const std::exception& e) {
            s.warnings.push_back(std::string("truth.json ignored: ") + e.what());
        }
    }
    s.volume = std::move(volume);
    image_ = std::move(s);
    registration_ = {};
    registration_.points_mm = image_->fiducials_mm;
    registration_.touched_mm.resize(image_->fiducials_mm.size());
    registration_.fre_mm.assign(image_->fiducials_mm.size(), std::numeric_limits<double>::quiet_NaN());
    plan_.reset();
    verify_.reset();
}

void CaseModel::completeLoadImage() {
    if (!image_) throw navigation::WorkflowRefused("load_image", "no image loaded");
    config::Json fid = config::Json::array();
    for (const auto& f : image_->fiducials_mm) fid.push_back(vec(f));
    workflow_.complete(Step::LOAD_IMAGE, {{"dicom_dir", std::filesystem::absolute(image_->dicom_dir).string()},
                                          {"series_uid", image_->series.series_uid},
                                          {"dims", {image_->series.dims.x(), image_->series.dims.y(), image_->series.dims.z()}},
                                          {"warnings", image_->warnings},
                                          {"fiducials_mm", fid}});
}

const ImplantPlan& CaseModel::setPlan(const std::string& implant_id, const Eigen::Vector3d& entry,
                                      const Eigen::Vector3d& apex) {
    if (!image_) throw navigation::WorkflowRefused("plan", "load the CBCT first");
    const auto& implant = planning::findImplant(library_, implant_id);
    auto plan = planning::makePlan(*image_->volume, implant, entry, apex);
    // The site's planner checks it against the traced anatomy.
    const config::Json planner_params{{"anatomy", planning::anatomyToJson(image_->anatomy)}};
    plan_ = roles_->planner(planner_params.dump())->check(*image_->volume, plan);
    return *plan_;
}

std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> CaseModel::suggestedPlan(const std::string& implant_id) const {
    if (!image_ || !image_->truth) return std::nullopt;
    const auto& implant = planning::findImplant(library_, implant_id);
    const Eigen::Vector3d entry = image_->truth->site46_crest_mm;
    return std::make_pair(entry, Eigen::Vector3d(entry + implant.spec.length_mm * image_->truth->site46_axis));
}

void CaseModel::completePlan() {
    if (!plan_) throw navigation::WorkflowRefused("plan", "no plan made");
    workflow_.complete(Step::PLAN, planning::planToJson(*plan_));
}

PivotProgress CaseModel::pivotProgress(const std::vector<Eigen::Isometry3d>& poses) {
    const auto o = pivotOptions();
    PivotProgress p;
    p.samples = poses.size();
    p.samples_needed = std::max(o.min_samples, ic::minimumSamples(o.method));
    p.spread_needed_deg = o.min_rotation_spread_deg;
    if (poses.size() >= 2) {
        std::vector<Eigen::Matrix3d> r;
        r.reserve(poses.size());
        for (const auto& m : poses) r.push_back(m.linear());
        const auto spread = ic::measureRotationSpread(r);
        p.spread_deg = spread.max_deg;
        p.second_axis_deg = spread.principal_deg.y();
    }
    const double fs = std::min(1.0, static_cast<double>(p.samples) / static_cast<double>(p.samples_needed));
    const double fr = std::min(1.0, p.spread_deg / p.spread_needed_deg);
    p.fraction = std::min(fs, fr);
    p.ready = fs >= 1.0 && fr >= 1.0;
    return p;
}

PivotOutcome CaseModel::calibratePivot(const std::vector<Eigen::Isometry3d>& poses, const ToolDefinition& tool) {
    PivotOutcome out;
    out.result = ic::calibratePivot(poses, pivotOptions());
    out.instrument.name = tool.name + "-pivot";
    out.instrument.tool = tool.name;
    out.instrument.tip_mm = out.result.tip_offset_mm;
    // The axis comes from the tool definition (or an instrument file from `trident calibrate axis`); else
    // the direction from the tool origin to the calibrated tip.
    out.instrument.axis = tool.axis ? tool.axis->normalized() : Eigen::Vector3d(out.result.tip_offset_mm.normalized());
    out.instrument.drill_model_to_tool = RigidTransform(frames::kDrillModel, tool.name);
    instrument_ = out.instrument;
    pivot_ = out.result;
    axis_drill_.reset();
    return out;
}

void CaseModel::loadInstrument(const std::filesystem::path& file) {
    instrument_ = roles_->instrumentModel()->load(file);
    pivot_.reset();
    axis_drill_.reset();
}

const ic::PivotResult& CaseModel::setBallDrillPivot(BallDrill which, const std::vector<Eigen::Isometry3d>& poses) {
    auto& slot = which == BallDrill::SHORT ? short_pivot_ : long_pivot_;
    slot = ic::calibratePivot(poses, pivotOptions());
    return *slot;
}

const std::optional<ic::PivotResult>& CaseModel::ballDrillPivot(BallDrill which) const {
    return which == BallDrill::SHORT ? short_pivot_ : long_pivot_;
}

const AxisDrillOutcome& CaseModel::calibrateAxisAndDrill(const AxisDrillSettings& settings, const ToolDefinition& tool) {
    if (!short_pivot_ || !long_pivot_) {
        throw navigation::WorkflowRefused("calibrate_instrument", "record the short and the long ball drill first");
    }
    AxisDrillOutcome out;
    out.settings = settings;
    out.short_pivot = *short_pivot_;
    out.long_pivot = *long_pivot_;
    out.axis = ic::calibrateAxis(*short_pivot_, settings.short_length_mm, *long_pivot_, settings.long_length_mm);
    // The ball drills' endpoints in the drill model: (0, 0, l) from the chuck face.
    out.drill = ic::calibrateDrillTwoBalls(Eigen::Vector3d(0, 0, settings.short_length_mm),
                                           Eigen::Vector3d(0, 0, settings.long_length_mm), out.axis);
    out.instrument = ic::makeInstrumentModel(tool.name + "-axis-drill", tool.name, out.axis, &out.drill,
                                             settings.mounted_length_mm);
    instrument_ = out.instrument;
    pivot_.reset();
    axis_drill_ = std::move(out);
    return *axis_drill_;
}

void CaseModel::completeCalibration() {
    if (!instrument_) throw navigation::WorkflowRefused("calibrate_instrument", "no instrument calibrated");
    ic::saveInstrumentFile(*instrument_, instrumentFile());
    config::Json j = {{"instrument", ic::toJson(*instrument_)}, {"instrument_file", instrumentFile().string()}};
    if (pivot_) j["pivot"] = ic::toJson(*pivot_);
    if (axis_drill_) {
        j["short_pivot"] = ic::toJson(axis_drill_->short_pivot);
        j["long_pivot"] = ic::toJson(axis_drill_->long_pivot);
        j["short_length_mm"] = axis_drill_->settings.short_length_mm;
        j["long_length_mm"] = axis_drill_->settings.long_length_mm;
        if (axis_drill_->settings.mounted_length_mm) j["mounted_length_mm"] = *axis_drill_->settings.mounted_length_mm;
        j["axis"] = ic::toJson(axis_drill_->axis);
        j["drill"] = ic::toJson(axis_drill_->drill);
    }
    workflow_.complete(Step::CALIBRATE_INSTRUMENT, j);
}

void CaseModel::touchFiducial(std::size_t k, const std::vector<Eigen::Isometry3d>& instrument_in_reference) {
    if (!image_ || k >= registration_.points_mm.size()) throw ConfigError("register", "no point " + std::to_string(k + 1));
    if (!instrument_) throw navigation::WorkflowRefused("register", "calibrate the instrument first");
    if (instrument_in_reference.empty()) {
        throw ConfigError("register", "no frame with both the instrument and the reference visible");
    }
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& m : instrument_in_reference) sum += m * instrument_->tip_mm;
    setTouchedPoint(k, sum / static_cast<double>(instrument_in_reference.size()));
}

void CaseModel::setTouchedPoint(std::size_t k, const Eigen::Vector3d& tip_in_reference_mm) {
    if (!image_ || k >= registration_.points_mm.size()) throw ConfigError("register", "no point " + std::to_string(k + 1));
    if (!tip_in_reference_mm.allFinite()) throw ConfigError("register", "the touched point is not finite");
    registration_.touched_mm[k] = tip_in_reference_mm;
    recomputeRegistration();
}

std::size_t CaseModel::addLandmark(const Eigen::Vector3d& image_mm) {
    if (!image_) throw navigation::WorkflowRefused("register", "load an image first");
    if (!image_mm.allFinite()) throw ConfigError("register", "the landmark is not finite");
    registration_.points_mm.push_back(image_mm);
    ++registration_.landmarks;
    registration_.touched_mm.emplace_back();
    registration_.fre_mm.push_back(std::numeric_limits<double>::quiet_NaN());
    return registration_.points_mm.size() - 1;
}

std::vector<Eigen::Vector3d> CaseModel::traceTips(const std::vector<Eigen::Isometry3d>& instrument_in_reference,
                                                  double spacing_mm) const {
    if (!instrument_) throw navigation::WorkflowRefused("register", "calibrate the instrument first");
    std::vector<Eigen::Vector3d> tips;
    for (const auto& m : instrument_in_reference) {
        const Eigen::Vector3d tip = m * instrument_->tip_mm;
        if (!tip.allFinite()) continue;
        if (tips.empty() || (tip - tips.back()).norm() > spacing_mm) tips.push_back(tip);
    }
    return tips;
}

void CaseModel::setTrace(std::vector<Eigen::Vector3d> trace_in_reference_mm) {
    if (!image_) throw navigation::WorkflowRefused("register", "load an image first");
    registration_.trace_mm = std::move(trace_in_reference_mm);
    recomputeRegistration();
}

void CaseModel::forgetFiducial(std::size_t k) {
    if (k < registration_.touched_mm.size()) registration_.touched_mm[k].reset();
    recomputeRegistration();
}

void CaseModel::setRegistrationLimits(const RegistrationLimits& limits) {
    registration_limits_ = limits;
    if (image_) recomputeRegistration();
}

std::vector<std::string> CaseModel::registrationMethods() const {
    std::vector<std::string> methods;
    for (const auto& name : roles_->registrationMethods()) {
        try {
            const auto kind = roles_->registration(name)->inputKind();
            if (kind == "points" || kind == "trace") methods.push_back(name);
        } catch (const Error&) {
            // a method that cannot be configured is not offered; registering with it names the reason
        }
    }
    return methods;
}

RegistrationMethod& CaseModel::methodPlugin() const {
    if (!method_plugin_) method_plugin_ = roles_->registration(method_);
    return *method_plugin_;
}

std::string CaseModel::registrationInputKind() const { return methodPlugin().inputKind(); }

void CaseModel::setRegistrationMethod(const std::string& plugin) {
    // Refuses a method the site does not offer, naming the site field.
    method_plugin_ = roles_->registration(plugin);
    method_ = plugin;
    if (image_) recomputeRegistration();
}

void CaseModel::recomputeRegistration() {
    registration_.result.reset();
    registration_.refusal.clear();
    registration_.retouch.clear();
    registration_.checks.clear();  // a new fit needs its own verification
    registration_.fre_mm.assign(registration_.touched_mm.size(), std::numeric_limits<double>::quiet_NaN());
    registration_.predicted_tre_mm = 0.0;
    std::vector<Eigen::Vector3d> fixed, moving;
    std::vector<std::size_t> index;
    for (std::size_t k = 0; k < registration_.touched_mm.size(); ++k) {
        if (!registration_.touched_mm[k]) continue;
        fixed.push_back(registration_.points_mm[k]);
        moving.push_back(*registration_.touched_mm[k]);
        index.push_back(k);
    }
    auto& method = methodPlugin();
    const bool trace = method.inputKind() == "trace";
    if (fixed.size() < 3 || (trace && registration_.trace_mm.empty())) return;
    std::vector<Eigen::Vector3d> targets;
    if (plan_) {
        targets = {plan_->entry_mm, plan_->apex_mm};
    } else if (image_->truth) {
        targets = {image_->truth->site46_crest_mm};
    }
    RegistrationInput input;
    input.ordered = true;  // fiducial k is the one selected when it was touched
    input.limits = registration_limits_;
    for (const auto& f : fixed) input.fixed.push_back({frames::kImage, f});
    for (const auto& m : moving) input.moving.push_back({frames::kReference, m});
    for (const auto& t : targets) input.targets.push_back({frames::kImage, t});
    if (trace) {
        for (const auto& p : registration_.trace_mm) input.trace.push_back({frames::kReference, p});
        input.volume = image_->volume.get();
    }
    auto r = method.registerPoints(input);
    for (std::size_t i = 0; i < index.size() && i < r.fre_mm.size(); ++i) registration_.fre_mm[index[i]] = r.fre_mm[i];
    registration_.method = method_;
    if (!r.accepted) {
        registration_.refusal = r.message;
        for (int i : r.retouch) registration_.retouch.push_back(index[static_cast<std::size_t>(i)]);
        return;
    }
    for (const auto& x : r.excluded) {
        if (x.moving_index >= 0) registration_.retouch.push_back(index[static_cast<std::size_t>(x.fixed_index)]);
    }
    if (!r.predicted_tre_mm.empty()) registration_.predicted_tre_mm = r.predicted_tre_mm.back();
    registration_.result = std::move(r);
}

const registration::LandmarkCheck& CaseModel::verifyLandmark(const Eigen::Vector3d& image_mm,
                                                              const std::vector<Eigen::Isometry3d>& instrument_in_reference) {
    if (!registration_.result) {
        throw navigation::WorkflowRefused("register", registration_.refusal.empty() ? "register first" : registration_.refusal);
    }
    if (!instrument_) throw navigation::WorkflowRefused("register", "calibrate the instrument first");
    if (instrument_in_reference.empty()) {
        throw ConfigError("register", "no frame with both the instrument and the reference visible");
    }
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& m : instrument_in_reference) sum += m * instrument_->tip_mm;
    registration_.checks.push_back(registration::checkLandmark(registration_.result->moving_to_fixed, image_mm,
                                                               sum / static_cast<double>(instrument_in_reference.size()),
                                                               registration_limits_.max_verification_error_mm));
    return registration_.checks.back();
}

std::optional<RigidTransform> CaseModel::referenceToImage() const {
    if (!registration_.result) return std::nullopt;
    return registration_.result->moving_to_fixed;
}

void CaseModel::completeRegistration() {
    if (!registration_.result) {
        throw navigation::WorkflowRefused("register", registration_.refusal.empty() ? "touch at least 3 fiducials"
                                                                                    : "refused: " + registration_.refusal);
    }
    if (!registration_.checks.empty() && registration_.checks.back().alarm) {
        const auto& c = registration_.checks.back();
        throw navigation::WorkflowRefused(
            "register", "the verification landmark lies " + registration::formatNumber(c.distance_mm) +
                            " mm from where the registration puts it (limit " + registration::formatNumber(c.limit_mm) +
                            " mm): re-touch the fiducials, or touch the landmark again");
    }
    const auto& r = *registration_.result;
    config::Json touched = config::Json::array();
    for (const auto& t : registration_.touched_mm) touched.push_back(t ? vec(*t) : config::Json());
    config::Json landmarks = config::Json::array();
    for (std::size_t k = registration_.points_mm.size() - registration_.landmarks; k < registration_.points_mm.size(); ++k)
        landmarks.push_back(vec(registration_.points_mm[k]));
    config::Json trace = config::Json::array();
    for (const auto& p : registration_.trace_mm) trace.push_back(vec(p));
    config::Json fre = config::Json::array();
    for (double f : registration_.fre_mm) fre.push_back(std::isnan(f) ? config::Json() : config::Json(f));
    config::Json checks = config::Json::array();
    for (const auto& c : registration_.checks) checks.push_back(registration::toJson(c));
    // "transform" and "parameters" as `trident register --json` writes them (the method's own report), so
    // `trident run --case` and `trident case` read the app's registration like the CLI's.
    const auto report = config::parseJson(r.report_json, "registration plugin '" + registration_.method + "' report");
    config::Json transform = {{"from", r.moving_to_fixed.from()}, {"to", r.moving_to_fixed.to()},
                              {"matrix", config::Json::array()}};
    for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col) transform["matrix"].push_back(r.moving_to_fixed.matrix().matrix()(row, col));
    workflow_.complete(Step::REGISTER, {{"accepted", true},
                                        {"plugin", registration_.method},
                                        {"method", r.method},
                                        {"transform", transform},
                                        {"parameters", report.value("parameters", config::Json::object())},
                                        {"reference_to_image", matrixJson(r.moving_to_fixed.matrix().matrix())},
                                        {"landmarks_mm", landmarks},
                                        {"touched_mm", touched},
                                        {"trace_mm", trace},
                                        {"fre_mm", fre},
                                        {"fre_rms_mm", r.fre_rms_mm},
                                        {"predicted_tre_mm", registration_.predicted_tre_mm},
                                        {"limits",
                                         {{"max_fre_mm", registration_limits_.max_fre_mm},
                                          {"max_fiducial_error_mm", registration_limits_.max_fiducial_error_mm},
                                          {"max_verification_error_mm", registration_limits_.max_verification_error_mm}}},
                                        {"verification", checks},
                                        {"warnings", r.warnings}});
}

std::unique_ptr<navigation::Navigator> CaseModel::makeNavigator(const std::string& instrument_tool,
                                                                const std::string& reference_tool,
                                                                double stale_after_ms, kernel::EventBus* events) const {
    if (!plan_ || !instrument_ || !registration_.result) return nullptr;
    navigation::NavigatorOptions o;
    o.stale_after_ms = stale_after_ms;
    o.instrument_tool = instrument_tool;
    o.reference_tool = reference_tool;
    if (image_) {
        o.nerve_canal_mm = image_->anatomy.nerve_canal_mm;
        o.nerve_canal_radius_mm = image_->anatomy.nerve_canal_radius_mm;
    }
    o.implant_radius_mm = plan_->implant.diameter_mm / 2.0;
    return std::make_unique<navigation::Navigator>(*instrument_, registration_.result->moving_to_fixed,
                                                   navigation::PlannedAxis{plan_->entry_mm, plan_->apex_mm}, o, events);
}

void CaseModel::completeNavigation(const std::vector<Eigen::Vector3d>& drilled_path_mm,
                                   const std::filesystem::path& session_log) {
    drilled_path_ = drilled_path_mm;
    config::Json pts = config::Json::array();
    for (const auto& p : drilled_path_) pts.push_back(vec(p));
    config::Json result = {{"drilled_path_mm", pts}, {"points", drilled_path_.size()}};
    if (!session_log.empty()) result["session_log"] = session_log.string();
    workflow_.complete(Step::NAVIGATE, result);
    verify_.reset();
}

const VerifyState& CaseModel::verify() {
    if (!plan_) throw navigation::WorkflowRefused("verify", "no plan");
    if (drilled_path_.size() < 2) {
        throw ConfigError("verify", "the drilled path has " + std::to_string(drilled_path_.size()) +
                                        " points; drill under navigation first");
    }
    VerifyState v;
    v.points = drilled_path_.size();
    const auto line = deviation::fitLine(drilled_path_);
    v.line_rms_mm = line.rms_mm;
    const auto [entry, apex] = deviation::boreholeEndpoints(drilled_path_, plan_->entry_mm, plan_->apex_mm);
    v.actual_entry_mm = entry;
    v.actual_apex_mm = apex;
    v.deviation = deviation::computeDeviation(plan_->entry_mm, plan_->apex_mm, entry, apex);
    verify_ = v;
    return *verify_;
}

const VerifyState& CaseModel::verifyFromPostop(const std::filesystem::path& dicom_dir) {
    if (!plan_ || !image_) throw navigation::WorkflowRefused("verify", "no plan");
    std::error_code ec;
    if (!std::filesystem::is_directory(dicom_dir, ec)) throw ConfigError(dicom_dir.string(), "no such folder");
    const Volume postop = roles_->volumeSource()->load(dicom_dir);
    const auto figures_dir = folder() / "postop";
    std::filesystem::create_directories(figures_dir);
    const auto e = roles_->postopEvaluator()->evaluate(*image_->volume, postop, *plan_, figures_dir);
    if (!e.accepted) throw ConfigError(dicom_dir.string(), "post-operative evaluation refused: " + e.message);
    VerifyState v;
    v.actual_entry_mm = e.actual_entry_mm;
    v.actual_apex_mm = e.actual_apex_mm;
    v.deviation = deviation::computeDeviation(plan_->entry_mm, plan_->apex_mm, e.actual_entry_mm, e.actual_apex_mm);
    v.postop_dir = std::filesystem::absolute(dicom_dir);
    v.evaluation_json = e.report_json;
    const auto report = config::parseJson(e.report_json, "post-operative evaluation report");
    for (const auto& f : report.value("figures", config::Json::array())) {
        if (f.is_string()) v.figures.push_back(figures_dir / f.get<std::string>());
    }
    verify_ = std::move(v);
    return *verify_;
}

void CaseModel::completeVerify() {
    if (!verify_) verify();
    const auto& d = verify_->deviation;
    config::Json source = {{"source", verify_->postop_dir.empty() ? "navigated drill path" : "post-op CBCT"}};
    if (!verify_->postop_dir.empty()) {
        source["postop_dir"] = verify_->postop_dir.string();
        source["evaluation"] = config::parseJson(verify_->evaluation_json, "post-operative evaluation report");
    }
    workflow_.complete(Step::VERIFY, {{"points", verify_->points},
                                      {"actual_entry_mm", vec(verify_->actual_entry_mm)},
                                      {"actual_apex_mm", vec(verify_->actual_apex_mm)},
                                      {"line_rms_mm", verify_->line_rms_mm},
                                      {"entry_mm", d.entry_mm},
                                      {"exit_mm", d.exit_mm},
                                      {"angle_deg", d.angle_deg},
                                      {"depth_mm", d.depth_mm},
                                      {"lateral_entry_mm", d.lateral_entry_mm},
                                      {"lateral_exit_mm", d.lateral_exit_mm},
                                      {"measured", source}});
}

std::vector<std::string> CaseModel::restore() {
    std::vector<std::string> problems;
    const auto attempt = [&](Step s, auto&& fn) {
        if (!workflow_.done(s)) return;
        try {
            fn(workflow_.result(s));
        } catch (const std::exception& e) {
            problems.push_back(std::string(navigation::toString(s)) + ": " + e.what());
        }
    };
    attempt(Step::LOAD_IMAGE, [&](const config::Json& j) {
        loadImage(j.at("dicom_dir").get<std::string>(), j.value("series_uid", ""));
    });
    attempt(Step::PLAN, [&](const config::Json& j) {
        const auto p = planning::planFromJson(j, (folder() / "plan.json").string());
        setPlan(p.implant.id, p.entry_mm, p.apex_mm);
    });
    attempt(Step::CALIBRATE_INSTRUMENT, [&](const config::Json& j) {
        // The saved instrument file when there is one (what navigation uses), else the step's copy.
        if (j.contains("instrument_file") && std::filesystem::exists(j.at("instrument_file").get<std::string>())) {
            instrument_ = ic::loadInstrumentFile(j.at("instrument_file").get<std::string>());
            return;
        }
        const config::JsonReader r(j.at("instrument"), (folder() / "calibrate_instrument.json").string(), "/instrument");
        instrument_ = ic::readInstrumentModel(r);
    });
    attempt(Step::REGISTER, [&](const config::Json& j) {
        if (const auto l = j.find("landmarks_mm"); l != j.end()) {
            for (const auto& p : *l) addLandmark(vecOf(p));
        }
        if (const auto t = j.find("trace_mm"); t != j.end()) {
            for (const auto& p : *t) registration_.trace_mm.push_back(vecOf(p));
        }
        const auto& touched = j.at("touched_mm");
        for (std::size_t k = 0; k < touched.size() && k < registration_.touched_mm.size(); ++k) {
            if (!touched[k].is_null()) registration_.touched_mm[k] = vecOf(touched[k]);
        }
        if (const auto plugin = j.find("plugin"); plugin != j.end() && plugin->is_string()) {
            const auto methods = registrationMethods();
            if (std::find(methods.begin(), methods.end(), plugin->get<std::string>()) == methods.end()) {
                throw ConfigError("register.json", "registered with '" + plugin->get<std::string>() +
                                                       "', which this site does not offer: register again");
            }
            method_ = plugin->get<std::string>();
            method_plugin_.reset();
        }
        recomputeRegistration();
        if (!registration_.result) {
            throw ConfigError("register.json", registration_.refusal.empty() ? "fewer than 3 touched fiducials"
                                                                             : "under this site's limits: " + registration_.refusal);
        }
        (void)matrixOf(j.at("reference_to_image"));
    });
    attempt(Step::NAVIGATE, [&](const config::Json& j) {
        drilled_path_.clear();
        for (const auto& p : j.at("drilled_path_mm")) drilled_path_.push_back(vecOf(p));
    });
    attempt(Step::VERIFY, [&](const config::Json& j) {
        const auto measured = j.value("measured", config::Json::object());
        if (measured.contains("postop_dir")) {
            verifyFromPostop(measured.at("postop_dir").get<std::string>());
        } else {
            verify();
        }
    });
    return problems;
}

}  // namespace trident::gui
