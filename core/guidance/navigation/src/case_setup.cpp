#include "trident/navigation/case_setup.hpp"

#include "trident/instrument_calibration/instrument_file.hpp"
#include "trident/planning/anatomy.hpp"
#include "trident/planning/plan_file.hpp"

namespace trident::navigation {
namespace {

using config::Json;
using config::JsonReader;

RigidTransform readRegistration(const JsonReader& r) {
    const JsonReader t = r.child("transform");
    const std::string from = t.requiredString("from");
    const std::string to = t.requiredString("to");
    if (from != frames::kReference) t.fail("from", "expected \"" + std::string(frames::kReference) + "\", got \"" + from + "\"");
    if (to != frames::kImage) t.fail("to", "expected \"" + std::string(frames::kImage) + "\", got \"" + to + "\"");
    const auto m = t.requiredNumbers("matrix", 16);
    Eigen::Matrix4d a;
    for (int i = 0; i < 16; ++i) a(i / 4, i % 4) = m[static_cast<std::size_t>(i)];
    const Eigen::Matrix3d R = a.topLeftCorner<3, 3>();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0 ||
        (a.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12) {
        t.fail("matrix", "expected a rigid transform (orthonormal rotation, det +1, last row 0 0 0 1)");
    }
    Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
    iso.linear() = R;
    iso.translation() = a.topRightCorner<3, 1>();
    return RigidTransform(from, to, iso);
}

struct PlanStep {
    ImplantPlan plan;
    planning::Anatomy anatomy;
    bool has_anatomy = false;
};

PlanStep readPlanStep(const JsonReader& r) {
    r.expectObject({"plan", "anatomy"});
    PlanStep s;
    s.plan = planning::readPlan(r.child("plan"));
    if (r.has("anatomy")) {
        s.anatomy = planning::anatomyFromJson(r.node().at("anatomy"), r.where("anatomy"));
        s.has_anatomy = true;
    }
    return s;
}

void requireKeys(const JsonReader& r, std::initializer_list<const char*> keys, const std::string& what) {
    if (!r.node().is_object()) r.failHere("expected " + what + " (a JSON object)");
    for (const char* k : keys) {
        if (!r.has(k)) r.fail(k, "missing; expected " + what);
    }
}

}  // namespace

void checkStepResult(Step step, const Json& result, const std::string& source) {
    const JsonReader r(result, source);
    switch (step) {
        case Step::LOAD_IMAGE: requireKeys(r, {"series"}, "the output of `trident dicom info --json`"); return;
        case Step::PLAN: readPlanStep(r); return;
        case Step::CALIBRATE_INSTRUMENT: instrument_calibration::readInstrumentModel(r); return;
        case Step::REGISTER: {
            requireKeys(r, {"fre_rms_mm"}, "the output of `trident register --json`");
            if (!r.optionalBool("accepted", true)) {
                const auto why = r.optionalString("message");
                r.fail("accepted", "a refused registration is never recorded" + (why ? " (" + *why + ")" : std::string()) +
                                       ": register again");
            }
            readRegistration(r);
            const double fre = r.requiredNumber("fre_rms_mm", 0.0, 1e6);
            if (r.has("parameters")) {  // the limits the registration was made under still hold
                const JsonReader p = r.child("parameters");
                if (const auto limit = p.maybeNumber("max_fre_mm", 0.0, 1e6); limit && fre > *limit) {
                    r.fail("fre_rms_mm", "FRE RMS " + std::to_string(fre) + " mm is beyond the registration's own limit of " +
                                             std::to_string(*limit) + " mm (" + p.where("max_fre_mm") + ")");
                }
            }
            return;
        }
        case Step::NAVIGATE:
            r.expectObject({"session_log", "frames", "valid_frames", "degraded_frames", "invalid_frames"});
            r.requiredString("session_log");
            r.requiredNumber("frames", 0, 1e12);
            return;
        case Step::VERIFY: requireKeys(r, {"trials", "summary"}, "the output of `trident report --json`"); return;
    }
}

CaseSetup loadCaseSetup(const CaseWorkflow& workflow) {
    std::vector<std::string> missing;
    for (Step s : {Step::PLAN, Step::CALIBRATE_INSTRUMENT, Step::REGISTER}) {
        if (!workflow.done(s)) missing.push_back(toString(s));
    }
    if (!missing.empty()) {
        std::string list;
        for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
        throw WorkflowRefused(workflow.folder().string(), "navigation needs the steps " + list + " done first");
    }
    const auto file = [&](Step s) { return (workflow.folder() / (std::string(toString(s)) + ".json")).string(); };
    const Json plan_json = workflow.result(Step::PLAN);
    const Json instrument_json = workflow.result(Step::CALIBRATE_INSTRUMENT);
    const Json registration_json = workflow.result(Step::REGISTER);
    const PlanStep plan = readPlanStep(JsonReader(plan_json, file(Step::PLAN)));
    CaseSetup setup;
    setup.plan = plan.plan;
    setup.instrument = instrument_calibration::readInstrumentModel(
        JsonReader(instrument_json, file(Step::CALIBRATE_INSTRUMENT)));
    setup.reference_to_image = readRegistration(JsonReader(registration_json, file(Step::REGISTER)));
    setup.options.instrument_tool = setup.instrument.tool;
    setup.options.implant_radius_mm = 0.5 * setup.plan.implant.diameter_mm;
    if (plan.has_anatomy) {
        setup.options.nerve_canal_mm = plan.anatomy.nerve_canal_mm;
        setup.options.nerve_canal_radius_mm = plan.anatomy.nerve_canal_radius_mm;
    }
    return setup;
}

Navigator CaseSetup::makeNavigator(kernel::EventBus* events) const {
    return Navigator(instrument, reference_to_image, PlannedAxis{plan.entry_mm, plan.apex_mm}, options, events);
}

}  // namespace trident::navigation
