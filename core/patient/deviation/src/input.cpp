// Plans, actual trajectories and trial series for `trident report`.
#include "trident/deviation/input.hpp"

#include "trident/sdk/errors.hpp"

namespace trident::deviation {
namespace {

using config::JsonReader;

// `key` or its alternative spelling; exactly one may be present.
Eigen::Vector3d pointOf(const JsonReader& node, const char* key, const char* alt) {
    const bool a = node.has(key), b = node.has(alt);
    if (a && b) node.fail(alt, std::string("give either \"") + key + "\" or \"" + alt + "\", not both");
    if (!a && !b) node.fail(key, std::string("required field is missing (expected [x, y, z] in mm; \"") + alt +
                                     "\" is also accepted)");
    return node.requiredVector3(a ? key : alt);
}

std::vector<Eigen::Vector3d> pointsOf(const JsonReader& node, const char* key) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& p : node.array(key)) out.push_back(p.asVector3());
    return out;
}

std::filesystem::path resolve(const std::filesystem::path& base, const std::string& p) {
    const std::filesystem::path path(p);
    return path.is_absolute() ? path : base / path;
}

}  // namespace

PlanAxis planAxisFromJson(const JsonReader& node) {
    if (!node.node().is_object()) node.failHere("expected a plan object, got " + config::describe(node.node()));
    PlanAxis plan;
    plan.entry = pointOf(node, "entry_mm", "entry");
    plan.apex = pointOf(node, "apex_mm", "apex");
    if ((plan.apex - plan.entry).norm() < 1e-6)
        node.fail(node.has("apex_mm") ? "apex_mm" : "apex", "the planned apex coincides with the planned entry");
    if (node.has("implant") && node.node().at("implant").is_object()) {
        const auto implant = node.child("implant");
        if (implant.has("diameter_mm")) plan.implant_diameter_mm = implant.requiredNumber("diameter_mm", 0.1, 20.0);
    }
    return plan;
}

PlanAxis loadPlanAxis(const std::filesystem::path& file) {
    const auto json = config::readJsonFile(file);
    return planAxisFromJson(JsonReader(json, file.string()));
}

ActualAxis actualAxisFromJson(const JsonReader& node, const PlanAxis& plan) {
    node.expectObject({"label", "entry", "apex", "entry_mm", "apex_mm", "borehole_points", "tip_path"});
    ActualAxis a;
    if (node.has("label")) a.label = node.requiredString("label");
    const bool given = node.has("entry") || node.has("apex") || node.has("entry_mm") || node.has("apex_mm");
    const int forms = (given ? 1 : 0) + (node.has("borehole_points") ? 1 : 0) + (node.has("tip_path") ? 1 : 0);
    if (forms != 1) {
        node.failHere(forms == 0 ? "expected the actual axis as \"entry\" + \"apex\", \"borehole_points\" or \"tip_path\""
                                 : "give only one of: \"entry\" + \"apex\", \"borehole_points\", \"tip_path\"");
    }
    if (given) {
        a.entry = pointOf(node, "entry", "entry_mm");
        a.apex = pointOf(node, "apex", "apex_mm");
        if ((a.apex - a.entry).norm() < 1e-6)
            node.fail(node.has("apex") ? "apex" : "apex_mm", "the actual apex coincides with the actual entry");
        return a;
    }
    const char* key = node.has("borehole_points") ? "borehole_points" : "tip_path";
    a.points = pointsOf(node, key);
    try {
        a.fit = fitLine(a.points);
        std::tie(a.entry, a.apex) = boreholeEndpoints(a.points, plan.entry, plan.apex);
    } catch (const ConfigError& e) {
        node.fail(key, e.what());
    }
    return a;
}

ActualAxis loadActualAxis(const std::filesystem::path& file, const PlanAxis& plan) {
    const auto json = config::readJsonFile(file);
    return actualAxisFromJson(JsonReader(json, file.string()), plan);
}

TrialRecord makeTrialRecord(std::string label, const PlanAxis& plan, const ActualAxis& actual) {
    auto r = makeTrialRecord(std::move(label), plan.entry, plan.apex, actual.entry, actual.apex);
    r.points = actual.points;
    r.fit = actual.fit;
    r.implant_diameter_mm = plan.implant_diameter_mm;
    return r;
}

TrialSeries loadTrialSeries(const std::filesystem::path& file) {
    const auto json = config::readJsonFile(file);
    const JsonReader root(json, file.string());
    root.expectObject({"trials", "parameters"});
    const auto base = file.parent_path();
    TrialSeries series;
    if (root.has("parameters")) series.parameters = root.child("parameters").node();
    const auto trials = root.array("trials");
    if (trials.empty()) root.fail("trials", "expected at least one trial");
    for (std::size_t i = 0; i < trials.size(); ++i) {
        const auto& t = trials[i];
        t.expectObject({"label", "plan", "actual"});
        const std::string label = t.has("label") ? t.requiredString("label") : "trial " + std::to_string(i + 1);
        PlanAxis plan;
        if (!t.has("plan")) t.fail("plan", "required field is missing (expected a plan object or a plan file path)");
        if (t.node().at("plan").is_string()) {
            const auto path = resolve(base, t.requiredString("plan"));
            try {
                plan = loadPlanAxis(path);
            } catch (const ConfigError& e) {
                t.fail("plan", e.what());
            }
        } else {
            plan = planAxisFromJson(t.child("plan"));
        }
        ActualAxis actual;
        if (!t.has("actual"))
            t.fail("actual", "required field is missing (expected an actual-axis object or a file path)");
        if (t.node().at("actual").is_string()) {
            const auto path = resolve(base, t.requiredString("actual"));
            try {
                actual = loadActualAxis(path, plan);
            } catch (const ConfigError& e) {
                t.fail("actual", e.what());
            }
        } else {
            actual = actualAxisFromJson(t.child("actual"), plan);
        }
        series.trials.push_back(makeTrialRecord(label, plan, actual));
    }
    return series;
}

}  // namespace trident::deviation
