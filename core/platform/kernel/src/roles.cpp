#include "trident/kernel/roles.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "trident/sdk/params.hpp"

namespace trident::kernel {
namespace {

// "site.json" for messages; "(no site file)" for the default site.
std::string siteName(const SiteConfig& site) {
    return site.file.empty() ? std::string("(no site file)") : site.file.string();
}

std::string number(double v) {
    std::ostringstream s;
    s.precision(3);
    s << v;
    return s.str();
}

// Runs a call into a plugin. A trident::Error is thrown again as the kernel's own copy: the plugin's
// exception object has its vtable in the plugin's library, which may be unloaded before a caller up
// the stack reads it. Anything else becomes a PluginError naming the plugin and the call.
template <class F>
auto guarded(const std::string& who, const char* call, F&& f) -> decltype(f()) {
    try {
        return f();
    } catch (const ConfigError& e) {
        const std::string what = e.what();
        const auto& where = e.where();
        throw ConfigError(where, where.empty() || what.size() < where.size() + 2 ? what : what.substr(where.size() + 2));
    } catch (const FrameMismatchError& e) {
        throw FrameMismatchError(e.what());
    } catch (const DeviceError& e) {
        throw DeviceError(e.what());
    } catch (const PluginError& e) {
        throw PluginError(e.what());
    } catch (const Error& e) {
        throw Error(e.what());
    } catch (const std::exception& e) {
        throw PluginError(who + ": " + call + " failed: " + e.what());
    } catch (...) {
        throw PluginError(who + ": " + call + " threw a non-standard exception");
    }
}

class GuardedVolumeSource final : public VolumeSource {
public:
    GuardedVolumeSource(std::shared_ptr<VolumeSource> inner, std::string who) : inner_(std::move(inner)), who_(std::move(who)) {}
    void configure(const PluginConfig& c) override { guarded(who_, "configure()", [&] { inner_->configure(c); }); }
    Volume load(const std::filesystem::path& path) override {
        return guarded(who_, "load()", [&] { return inner_->load(path); });
    }

private:
    std::shared_ptr<VolumeSource> inner_;
    std::string who_;
};

class GuardedPlanner final : public Planner {
public:
    GuardedPlanner(std::shared_ptr<Planner> inner, std::string who) : inner_(std::move(inner)), who_(std::move(who)) {}
    void configure(const PluginConfig& c) override { guarded(who_, "configure()", [&] { inner_->configure(c); }); }
    ImplantPlan check(const Volume& volume, ImplantPlan plan) override {
        return guarded(who_, "check()", [&] { return inner_->check(volume, std::move(plan)); });
    }

private:
    std::shared_ptr<Planner> inner_;
    std::string who_;
};

class GuardedReporter final : public Reporter {
public:
    GuardedReporter(std::shared_ptr<Reporter> inner, std::string who) : inner_(std::move(inner)), who_(std::move(who)) {}
    void configure(const PluginConfig& c) override { guarded(who_, "configure()", [&] { inner_->configure(c); }); }
    std::vector<TrialDeviation> report(const std::vector<Trial>& trials, const std::filesystem::path& out) override {
        return guarded(who_, "report()", [&] { return inner_->report(trials, out); });
    }

private:
    std::shared_ptr<Reporter> inner_;
    std::string who_;
};

class GuardedInstrumentModel final : public InstrumentModelSource {
public:
    GuardedInstrumentModel(std::shared_ptr<InstrumentModelSource> inner, std::string who)
        : inner_(std::move(inner)), who_(std::move(who)) {}
    void configure(const PluginConfig& c) override { guarded(who_, "configure()", [&] { inner_->configure(c); }); }
    InstrumentModel load(const std::filesystem::path& path) override {
        return guarded(who_, "load()", [&] { return inner_->load(path); });
    }

private:
    std::shared_ptr<InstrumentModelSource> inner_;
    std::string who_;
};

class GuardedEvaluator final : public PostopEvaluator {
public:
    GuardedEvaluator(std::shared_ptr<PostopEvaluator> inner, std::string who) : inner_(std::move(inner)), who_(std::move(who)) {}
    void configure(const PluginConfig& c) override { guarded(who_, "configure()", [&] { inner_->configure(c); }); }
    PostopEvaluation evaluate(const Volume& preop, const Volume& postop, const ImplantPlan& plan,
                              const std::filesystem::path& figures) override {
        return guarded(who_, "evaluate()", [&] { return inner_->evaluate(preop, postop, plan, figures); });
    }

private:
    std::shared_ptr<PostopEvaluator> inner_;
    std::string who_;
};

class GuardedRegistration final : public RegistrationMethod {
public:
    GuardedRegistration(std::shared_ptr<RegistrationMethod> inner, std::string who, std::string plugin)
        : inner_(std::move(inner)), who_(std::move(who)), plugin_(std::move(plugin)) {}
    void configure(const PluginConfig& c) override { guarded(who_, "configure()", [&] { inner_->configure(c); }); }
    std::string inputKind() const override { return guarded(who_, "inputKind()", [&] { return inner_->inputKind(); }); }
    RegistrationResult registerPoints(const RegistrationInput& input) override {
        auto result = guarded(who_, "registerPoints()", [&] { return inner_->registerPoints(input); });
        return enforceRegistrationPolicy(std::move(result), input, plugin_);
    }

private:
    std::shared_ptr<RegistrationMethod> inner_;
    std::string who_;
    std::string plugin_;
};

RegistrationResult refuse(RegistrationResult r, std::string code, std::string message) {
    r.accepted = false;
    r.refusal = std::move(code);
    r.message = std::move(message);
    return r;
}

}  // namespace

std::string_view defaultPlugin(PluginKind role) {
    switch (role) {
        case PluginKind::VolumeSource: return "dicom_cbct_loader";
        case PluginKind::Registration: return kDefaultRegistrationMethods[0];
        case PluginKind::Planner: return "implant_planner";
        case PluginKind::Reporter: return "deviation_report";
        case PluginKind::InstrumentModel: return "instrument_file";
        case PluginKind::PostopEvaluation: return "postop_evaluation";
        default: return "";
    }
}

RegistrationResult enforceRegistrationPolicy(RegistrationResult r, const RegistrationInput& input,
                                             const std::string& method) {
    const std::string who = "registration method '" + method + "'";
    if (!r.accepted) {
        if (r.refusal.empty()) r.refusal = "refused";
        if (r.message.empty()) r.message = who + " refused the registration without giving a reason";
        return r;
    }
    const std::string fixed = input.fixed.empty() ? std::string(frames::kImage) : input.fixed.front().frame;
    const std::string moving = !input.moving.empty() ? input.moving.front().frame
                               : !input.trace.empty() ? input.trace.front().frame
                                                      : std::string(frames::kReference);
    const auto& t = r.moving_to_fixed;
    if (t.from() != moving || t.to() != fixed) {
        return refuse(std::move(r), "frame_mismatch",
                      who + " returned " + t.describe() + " for points from '" + moving + "' to '" + fixed +
                          "': refused");
    }
    const Eigen::Matrix4d m = t.matrix().matrix();
    const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
    if (!m.allFinite() || (rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        rot.determinant() < 0.0 || (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
        return refuse(std::move(r), "not_rigid", who + " returned a transform that is not a rigid motion: refused");
    }
    const auto& limits = input.limits;
    if (!std::isfinite(r.fre_rms_mm) || r.fre_rms_mm > limits.max_fre_mm) {
        return refuse(std::move(r), "poor_fit",
                      who + " returned a fit with RMS residual " + number(r.fre_rms_mm) +
                          " mm, beyond the site's registration.max_fre_mm " + number(limits.max_fre_mm) + " mm: refused");
    }
    if (r.surface_rms_mm && !(*r.surface_rms_mm <= limits.max_fre_mm)) {
        return refuse(std::move(r), "poor_fit",
                      who + " returned a surface RMS of " + number(*r.surface_rms_mm) +
                          " mm, beyond the site's registration.max_fre_mm " + number(limits.max_fre_mm) + " mm: refused");
    }
    for (std::size_t i = 0; i < r.fre_mm.size(); ++i) {
        if (std::isfinite(r.fre_mm[i]) && r.fre_mm[i] > limits.max_fiducial_error_mm) {
            r.retouch = {static_cast<int>(i)};
            return refuse(std::move(r), "poor_fit",
                          who + " returned fiducial " + std::to_string(i + 1) + " with FRE " + number(r.fre_mm[i]) +
                              " mm, beyond the site's registration.max_fiducial_error_mm " +
                              number(limits.max_fiducial_error_mm) + " mm: refused");
        }
    }
    return r;
}

Json registrationJson(const RegistrationResult& r, const std::string& plugin) {
    Json j = Json::object();
    try {
        j = parseJson(r.report_json, "registration plugin '" + plugin + "' report");
    } catch (const ConfigError& e) {
        j["warnings"] = Json::array({std::string("the method's report is not JSON: ") + e.what()});
    }
    if (!j.is_object()) j = Json::object();
    j["plugin"] = plugin;
    j["method"] = r.method;
    j["accepted"] = r.accepted;
    if (r.accepted && !j.contains("transform")) {
        Json matrix = Json::array();
        for (int row = 0; row < 4; ++row)
            for (int col = 0; col < 4; ++col) matrix.push_back(r.moving_to_fixed.matrix().matrix()(row, col));
        j["transform"] = {{"from", r.moving_to_fixed.from()}, {"to", r.moving_to_fixed.to()}, {"matrix", matrix}};
    }
    if (r.accepted && !j.contains("fre_rms_mm")) j["fre_rms_mm"] = r.fre_rms_mm;
    if (!r.accepted) {
        j.erase("transform");  // a refused fit is never written where a registration is read from
        j["reason"] = r.refusal;
        j["message"] = r.message;
        j["retouch"] = r.retouch;
    }
    return j;
}

template <class T>
std::shared_ptr<T> PatientRoles::create(PluginKind role, DeviceSpec spec, bool from_site, const std::string& overrides) const {
    const std::string kind(toString(role));
    const std::string field = siteName(site_) + ": " + (from_site ? spec.pointer + "/plugin" : "/" + kind + " (default)");
    const LoadedPlugin* loaded = registry_.find(spec.plugin);
    if (!loaded) {
        std::string names;
        for (const auto& p : registry_.loaded()) names += (names.empty() ? "" : ", ") + p.manifest.name;
        std::string why = "plugin '" + spec.plugin + "' is not loaded (loaded: " + (names.empty() ? "none" : names) + ")";
        for (const auto& r : registry_.refused()) {
            if (r.file.stem().string() == spec.plugin) why += "; " + r.file.string() + " was refused: " + r.reason;
        }
        throw ConfigError(field, why);
    }
    if (std::find(loaded->kinds.begin(), loaded->kinds.end(), role) == loaded->kinds.end()) {
        std::string kinds;
        for (auto k : loaded->kinds) kinds += (kinds.empty() ? "" : ", ") + std::string(toString(k));
        throw ConfigError(field, "plugin '" + spec.plugin + "' is not a " + kind + " (it provides: " + kinds + ")");
    }
    const std::string who = kind + " plugin '" + spec.plugin + "'";
    std::shared_ptr<T> object;
    if constexpr (std::is_same_v<T, VolumeSource>) {
        object = std::make_shared<GuardedVolumeSource>(registry_.createVolumeSource(spec.plugin), who);
    } else if constexpr (std::is_same_v<T, Planner>) {
        object = std::make_shared<GuardedPlanner>(registry_.createPlanner(spec.plugin), who);
    } else if constexpr (std::is_same_v<T, Reporter>) {
        object = std::make_shared<GuardedReporter>(registry_.createReporter(spec.plugin), who);
    } else if constexpr (std::is_same_v<T, InstrumentModelSource>) {
        object = std::make_shared<GuardedInstrumentModel>(registry_.createInstrumentModelSource(spec.plugin), who);
    } else if constexpr (std::is_same_v<T, PostopEvaluator>) {
        object = std::make_shared<GuardedEvaluator>(registry_.createPostopEvaluator(spec.plugin), who);
    } else {
        static_assert(std::is_same_v<T, RegistrationMethod>);
        object = std::make_shared<GuardedRegistration>(registry_.createRegistration(spec.plugin), who, spec.plugin);
    }
    PluginConfig config = spec.config;
    if (overrides != "{}") {
        auto params = parseJson(config.params_json, config.where());
        params.merge_patch(parseJson(overrides, "command-line options"));
        config.params_json = params.dump();
    }
    if (!from_site) {
        config.source = siteName(site_);
        config.pointer = "/" + kind + "/params";
        config.base_dir = site_.file.empty() ? std::filesystem::path() : std::filesystem::absolute(site_.file).parent_path();
    }
    object->configure(config);
    return object;
}

template <class T>
std::shared_ptr<T> PatientRoles::create(PluginKind role, const std::optional<DeviceSpec>& spec,
                                        const std::string& overrides) const {
    if (spec) return create<T>(role, *spec, true, overrides);
    DeviceSpec fallback;
    fallback.plugin = std::string(defaultPlugin(role));
    return create<T>(role, fallback, false, overrides);
}

std::shared_ptr<VolumeSource> PatientRoles::volumeSource(const std::string& overrides) const {
    return create<VolumeSource>(PluginKind::VolumeSource, site_.roles.volume_source, overrides);
}
std::shared_ptr<Planner> PatientRoles::planner(const std::string& overrides) const {
    return create<Planner>(PluginKind::Planner, site_.roles.planner, overrides);
}
std::shared_ptr<Reporter> PatientRoles::reporter(const std::string& overrides) const {
    return create<Reporter>(PluginKind::Reporter, site_.roles.reporter, overrides);
}
std::shared_ptr<InstrumentModelSource> PatientRoles::instrumentModel(const std::string& overrides) const {
    return create<InstrumentModelSource>(PluginKind::InstrumentModel, site_.roles.instrument_model, overrides);
}
std::shared_ptr<PostopEvaluator> PatientRoles::postopEvaluator(const std::string& overrides) const {
    return create<PostopEvaluator>(PluginKind::PostopEvaluation, site_.roles.postop_evaluation, overrides);
}

std::vector<DeviceSpec> PatientRoles::registrationSpecs() const {
    if (!site_.roles.registration.empty()) return site_.roles.registration;
    std::vector<DeviceSpec> specs;
    for (std::string_view name : kDefaultRegistrationMethods) {
        // The first default is always offered (a missing one is an error when used); the others when loaded.
        if (!specs.empty() && !registry_.find(std::string(name))) continue;
        DeviceSpec spec;
        spec.plugin = std::string(name);
        specs.push_back(spec);
    }
    return specs;
}

std::vector<std::string> PatientRoles::registrationMethods() const {
    std::vector<std::string> names;
    for (const auto& spec : registrationSpecs()) {
        const auto* p = registry_.find(spec.plugin);
        if (p && std::find(p->kinds.begin(), p->kinds.end(), PluginKind::Registration) != p->kinds.end())
            names.push_back(spec.plugin);
    }
    return names;
}

std::string PatientRoles::defaultRegistrationMethod() const { return registrationSpecs().front().plugin; }

std::string PatientRoles::registrationMethodFor(const std::string& kind, const std::string& what) const {
    std::string offered;
    for (const auto& name : registrationMethods()) {
        const auto method = registration(name);
        if (method->inputKind() == kind) return name;
        offered += (offered.empty() ? "" : ", ") + name + " (input '" + method->inputKind() + "')";
    }
    throw ConfigError(what, "needs a registration method of input kind '" + kind + "', and the site offers none (" +
                                (offered.empty() ? "no method loaded" : offered) + ")");
}

std::shared_ptr<RegistrationMethod> PatientRoles::registration(const std::string& plugin,
                                                               const std::string& overrides) const {
    const auto specs = registrationSpecs();
    const bool from_site = !site_.roles.registration.empty();
    if (plugin.empty()) return create<RegistrationMethod>(PluginKind::Registration, specs.front(), from_site, overrides);
    for (const auto& spec : specs) {
        if (spec.plugin == plugin) return create<RegistrationMethod>(PluginKind::Registration, spec, from_site, overrides);
    }
    std::string offered;
    for (const auto& spec : specs) offered += (offered.empty() ? "" : ", ") + spec.plugin;
    throw ConfigError(siteName(site_) + ": /registration/methods",
                      "registration method '" + plugin + "' is not offered by this site (offered: " + offered + ")");
}

RegistrationLimits PatientRoles::registrationLimits() const {
    RegistrationLimits limits;
    if (site_.registration.max_fre_mm) limits.max_fre_mm = *site_.registration.max_fre_mm;
    if (site_.registration.max_fiducial_error_mm) limits.max_fiducial_error_mm = *site_.registration.max_fiducial_error_mm;
    if (site_.registration.max_verification_error_mm)
        limits.max_verification_error_mm = *site_.registration.max_verification_error_mm;
    return limits;
}

std::vector<RoleBinding> PatientRoles::bindings() const {
    std::vector<RoleBinding> out;
    const auto bind = [&](PluginKind role, const DeviceSpec* spec, const std::string& fallback, bool is_default) {
        RoleBinding b;
        b.role = role;
        b.from_site = spec != nullptr;
        b.is_default = is_default;
        b.plugin = spec ? spec->plugin : fallback;
        b.field = spec ? siteName(site_) + ": " + spec->pointer + "/plugin" : "(default)";
        const auto* p = registry_.find(b.plugin);
        if (!p) {
            b.problem = "not loaded";
        } else if (std::find(p->kinds.begin(), p->kinds.end(), role) == p->kinds.end()) {
            b.problem = "not a " + std::string(toString(role));
        }
        out.push_back(b);
    };
    const auto one = [&](PluginKind role, const std::optional<DeviceSpec>& spec) {
        bind(role, spec ? &*spec : nullptr, std::string(defaultPlugin(role)), true);
    };
    one(PluginKind::VolumeSource, site_.roles.volume_source);
    const auto specs = registrationSpecs();
    for (std::size_t i = 0; i < specs.size(); ++i) {
        bind(PluginKind::Registration, site_.roles.registration.empty() ? nullptr : &specs[i], specs[i].plugin, i == 0);
    }
    one(PluginKind::Planner, site_.roles.planner);
    one(PluginKind::Reporter, site_.roles.reporter);
    one(PluginKind::InstrumentModel, site_.roles.instrument_model);
    one(PluginKind::PostopEvaluation, site_.roles.postop_evaluation);
    return out;
}

}  // namespace trident::kernel
