#pragma once
// The case of the clinical app, free of Qt: what each workflow step produced, and saved through
// CaseWorkflow so that a case can be closed and reopened. The volume, the plan check, the instrument file
// and the registration come from the site's plugins (kernel/roles.hpp: volume_source, planner,
// instrument_model, registration); bead localisation, pivot calibration and deviation from the core
// libraries. Each complete*() saves its step (and the workflow invalidates the steps that depend on it).
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "trident/deviation/deviation.hpp"
#include "trident/dicom/series.hpp"
#include "trident/instrument_calibration/axis.hpp"
#include "trident/instrument_calibration/drill.hpp"
#include "trident/instrument_calibration/pivot.hpp"
#include "trident/kernel/session.hpp"
#include "trident/navigation/navigator.hpp"
#include "trident/navigation/workflow.hpp"
#include "trident/phantom/phantom.hpp"
#include "trident/planning/anatomy.hpp"
#include "trident/planning/implant_library.hpp"
#include "trident/registration/paired.hpp"
#include "trident/sdk/instrument.hpp"
#include "trident/sdk/planner.hpp"
#include "trident/sdk/volume.hpp"

namespace trident::gui {

struct ImageState {
    std::filesystem::path dicom_dir;
    dicom::SeriesInfo series;
    std::shared_ptr<const Volume> volume;
    std::vector<std::string> warnings;             // the loader's and the fiducial search's
    std::vector<Eigen::Vector3d> fiducials_mm;     // layout order, image frame
    std::size_t beads_found = 0;
    std::optional<phantom::PhantomTruth> truth;    // truth.json beside the DICOM folder (phantoms)
    planning::Anatomy anatomy;                     // traced anatomy (from the truth for phantoms)
};

struct PivotOutcome {
    instrument_calibration::PivotResult result;
    InstrumentModel instrument;
};

// Live progress of a pivot recording: rotation coverage against what the calibration needs.
struct PivotProgress {
    std::size_t samples = 0, samples_needed = 0;
    double spread_deg = 0.0, spread_needed_deg = 0.0;     // largest angle from the mean rotation
    double second_axis_deg = 0.0;                        // second principal spread (warning when small)
    double fraction = 0.0;                               // 0..1, min of samples and spread progress
    bool ready = false;
};

// Axis and drill calibration (paper section 2.3.2-2.3.3) from the pivots of a short and a long ball drill.
// The drill model frame has its origin on the chuck face and +z along the drill towards the tip, so a ball
// drill of effective length l ends at (0, 0, l) in it.
enum class BallDrill { SHORT, LONG };

struct AxisDrillSettings {
    double short_length_mm = 20.0;  // l1
    double long_length_mm = 32.0;   // l2
    std::optional<double> mounted_length_mm;  // l3 of the surgery drill (eq. 18); default: the long drill's tip
};

struct AxisDrillOutcome {
    AxisDrillSettings settings;
    instrument_calibration::PivotResult short_pivot, long_pivot;
    instrument_calibration::AxisCalibration axis;    // eqs. 14-18
    instrument_calibration::DrillCalibration drill;  // eqs. 21-23 (two balls and an artificial third point)
    InstrumentModel instrument;
};

struct RegistrationState {
    // The image points touched: the tube's fiducials found in the image, then the landmarks added by hand
    // (a cusp, a bead; image frame). Trace methods use them as the coarse start.
    std::vector<Eigen::Vector3d> points_mm;
    std::size_t landmarks = 0;                               // how many of points_mm were added by hand (the last)
    std::vector<std::optional<Eigen::Vector3d>> touched_mm;  // per point: tip in the reference frame
    std::vector<Eigen::Vector3d> trace_mm;                   // trace methods: the teeth traced, reference frame
    std::string method;                                      // the registration plugin that made `result`
    std::optional<RegistrationResult> result;                // an accepted fit within the site's limits, else none
    std::vector<double> fre_mm;                              // per fiducial (NaN: not touched or not used)
    double predicted_tre_mm = 0.0;                           // at the planned apex (entry when no plan)
    std::string refusal;               // why there is no registration (empty: there is one, or < 3 touched)
    std::vector<std::size_t> retouch;  // the fiducials to touch again (refused fits, excluded outliers)
    std::vector<registration::LandmarkCheck> checks;  // verification landmarks touched since the last fit
};

struct VerifyState {
    std::size_t points = 0;  // the drilled path's (0 when measured from a post-op CBCT)
    Eigen::Vector3d actual_entry_mm = Eigen::Vector3d::Zero(), actual_apex_mm = Eigen::Vector3d::Zero();
    deviation::Deviation deviation;
    double line_rms_mm = 0.0;
    // From a post-operative CBCT (verifyFromPostop): its folder, the evaluator's report (JSON text) and the
    // pictures it wrote (fused slices along and across the implant, the registration's checkerboard).
    std::filesystem::path postop_dir;
    std::string evaluation_json;
    std::vector<std::filesystem::path> figures;
};

class CaseModel {
public:
    // `roles`: the site's plugins (the app's session); without, the bundled plugins' defaults.
    explicit CaseModel(const std::filesystem::path& folder, const kernel::PatientRoles* roles = nullptr);

    navigation::CaseWorkflow& workflow() { return workflow_; }
    const navigation::CaseWorkflow& workflow() const { return workflow_; }
    const std::filesystem::path& folder() const { return workflow_.folder(); }
    // Restores the done steps from their saved results (volume reloaded, plan, instrument, registration);
    // returns what could not be restored (the step is then shown as not done).
    std::vector<std::string> restore();

    // Step 1: load image. Throws ConfigError with a message for the user on a bad folder.
    static dicom::FolderScan scanFolder(const std::filesystem::path& dir);
    void loadImage(const std::filesystem::path& dicom_dir, const std::string& series_uid = "");
    void completeLoadImage();
    const std::optional<ImageState>& image() const { return image_; }

    // Step 2: plan.
    const std::vector<planning::ImplantLibraryEntry>& library() const { return library_; }
    // Makes and checks the plan (throws ConfigError for entry/apex outside the volume and the like).
    const ImplantPlan& setPlan(const std::string& implant_id, const Eigen::Vector3d& entry, const Eigen::Vector3d& apex);
    // A plan at the phantom's 46 site along its ideal axis (phantom cases only; nullopt otherwise).
    std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> suggestedPlan(const std::string& implant_id) const;
    void completePlan();
    const std::optional<ImplantPlan>& plan() const { return plan_; }

    // Step 3: calibrate the instrument (pivot: tip, axis from the tool definition; or axis and drill from two
    // ball drills; or an instrument file).
    static PivotProgress pivotProgress(const std::vector<Eigen::Isometry3d>& poses);
    PivotOutcome calibratePivot(const std::vector<Eigen::Isometry3d>& poses, const ToolDefinition& tool);
    void loadInstrument(const std::filesystem::path& file);
    // Pivot-calibrates one ball drill (throws CalibrationRefused); both done: calibrateAxisAndDrill.
    const instrument_calibration::PivotResult& setBallDrillPivot(BallDrill which,
                                                                 const std::vector<Eigen::Isometry3d>& poses);
    const std::optional<instrument_calibration::PivotResult>& ballDrillPivot(BallDrill which) const;
    // Axis (eqs. 14-18) and drill model (eqs. 21-23) through core/calibration/instrument_calibration; the result is the
    // case's instrument. Throws WorkflowRefused without both pivots, CalibrationRefused on bad lengths.
    const AxisDrillOutcome& calibrateAxisAndDrill(const AxisDrillSettings& settings, const ToolDefinition& tool);
    const std::optional<AxisDrillOutcome>& axisDrill() const { return axis_drill_; }
    // Saves the instrument file (instrumentFile(), validated on write) and the step; navigation (also after
    // reopening the case) uses that file.
    void completeCalibration();
    std::filesystem::path instrumentFile() const { return folder() / "instrument.json"; }
    const std::optional<InstrumentModel>& instrument() const { return instrument_; }
    const std::optional<instrument_calibration::PivotResult>& pivot() const { return pivot_; }

    // Step 4: register. `instrument_in_reference` are recorded instrument -> reference poses; their tip
    // (mean) is the touched point of image point k (registration().points_mm). Redoing a point replaces it.
    // Each fiducial is touched in the table's order (the pairing is as given); a fit beyond the limits
    // leaves no registration, the refusal and the fiducials to re-touch in registration().
    // The registration method is one of the site's methods (registrationMethods(); default: the first): a
    // point method fits the touched points; a trace method (input kind "trace") matches the trace to the
    // image's teeth from the coarse start of at least 3 touched points.
    std::vector<std::string> registrationMethods() const;
    void setRegistrationMethod(const std::string& plugin);
    const std::string& registrationMethod() const { return method_; }
    std::string registrationInputKind() const;  // "points" or "trace": the current method's
    // A landmark picked in the image (image frame, mm), appended to the points to touch; returns its index.
    std::size_t addLandmark(const Eigen::Vector3d& image_mm);
    // The trace: tip positions (reference frame) of recorded instrument -> reference poses, a point kept
    // only once the tip has moved more than `spacing_mm` from the last one kept (a tip at rest adds one point).
    std::vector<Eigen::Vector3d> traceTips(const std::vector<Eigen::Isometry3d>& instrument_in_reference,
                                           double spacing_mm = 0.2) const;
    void setTrace(std::vector<Eigen::Vector3d> trace_in_reference_mm);  // replaces the trace, refits
    void setRegistrationLimits(const RegistrationLimits& limits);
    const RegistrationLimits& registrationLimits() const { return registration_limits_; }
    void touchFiducial(std::size_t k, const std::vector<Eigen::Isometry3d>& instrument_in_reference);
    // The same with the touched point itself (reference frame), e.g. a live touch (live_touches.hpp).
    void setTouchedPoint(std::size_t k, const Eigen::Vector3d& tip_in_reference_mm);
    void forgetFiducial(std::size_t k);
    // Verification: a landmark not used for the registration (a bead, a cusp) at `image_mm`, touched
    // (the tip of `instrument_in_reference`, mean). Alarm above max_verification_error_mm.
    const registration::LandmarkCheck& verifyLandmark(const Eigen::Vector3d& image_mm,
                                                      const std::vector<Eigen::Isometry3d>& instrument_in_reference);
    // Refuses without a registration, or when the last verification landmark raised the alarm.
    void completeRegistration();
    const RegistrationState& registration() const { return registration_; }
    std::optional<RigidTransform> referenceToImage() const;

    // Step 5: navigate. Guidance from a pose older than stale_after_ms is STALE (the site's safety limit).
    std::unique_ptr<navigation::Navigator> makeNavigator(const std::string& instrument_tool,
                                                         const std::string& reference_tool, double stale_after_ms,
                                                         kernel::EventBus* events) const;
    // `session_log`: the navigation's session log (recorded in the step, so `trident case status` and
    // `trident replay` find it); empty when none was written.
    void completeNavigation(const std::vector<Eigen::Vector3d>& drilled_path_mm,
                            const std::filesystem::path& session_log = {});
    const std::vector<Eigen::Vector3d>& drilledPath() const { return drilled_path_; }

    // Step 6: verify (the drilled path fitted and compared with the plan).
    const VerifyState& verify();
    // Or, as clinics measure it: the implant in a post-operative CBCT (the site's volume source loads it, its
    // post-op evaluator registers it to the case's image and finds the implant), against the plan. A refused
    // evaluation throws ConfigError with the evaluator's reason and keeps the previous verification.
    const VerifyState& verifyFromPostop(const std::filesystem::path& dicom_dir);
    void completeVerify();
    const std::optional<VerifyState>& verification() const { return verify_; }

private:
    void recomputeRegistration();

    std::unique_ptr<kernel::Session> own_session_;  // when no roles were given
    const kernel::PatientRoles* roles_ = nullptr;
    std::string method_;
    // The plugin of method_, made once per choice: a trace method keeps its enamel surface between fits.
    RegistrationMethod& methodPlugin() const;
    mutable std::shared_ptr<RegistrationMethod> method_plugin_;
    navigation::CaseWorkflow workflow_;
    std::vector<planning::ImplantLibraryEntry> library_;
    std::optional<ImageState> image_;
    std::optional<ImplantPlan> plan_;
    std::optional<InstrumentModel> instrument_;
    std::optional<instrument_calibration::PivotResult> pivot_;
    std::optional<instrument_calibration::PivotResult> short_pivot_, long_pivot_;
    std::optional<AxisDrillOutcome> axis_drill_;
    RegistrationState registration_;
    RegistrationLimits registration_limits_;
    std::vector<Eigen::Vector3d> drilled_path_;
    std::optional<VerifyState> verify_;
};

}  // namespace trident::gui
