#pragma once
// The patient side's plugins, one per role: the volume source, the registration methods, the planner,
// the reporter, the instrument model and the post-operative evaluator. Each is the plugin the site
// names ({"plugin": NAME, "params": {...}}) or, where the site names none, the in-tree default.
//
// Every object handed out is created through the registry, configured with the site's parameters and
// wrapped: an exception that is not a trident::Error becomes a PluginError naming the plugin and the
// call, and every registration a method accepts is checked again here against the site's limits and
// frames (a third-party method is held to the same policy as the in-tree one).
//
// Refusals, in the order they are checked, each naming the site field (`site.json: /planner/plugin`):
// the plugin is not loaded (with the plugins that are), it does not provide the role's kind (with the
// kinds it provides), or it rejects its parameters.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "trident/kernel/plugin_registry.hpp"
#include "trident/kernel/site_config.hpp"
#include "trident/sdk/params.hpp"

namespace trident::kernel {

// The in-tree plugin serving a patient-side role when the site names none.
std::string_view defaultPlugin(PluginKind role);
// Registration methods offered when the site lists none: fiducial first; the others when loaded.
inline constexpr std::string_view kDefaultRegistrationMethods[] = {"fiducial_registration", "trace_registration"};

struct RoleBinding {
    PluginKind role = PluginKind::VolumeSource;
    std::string plugin;
    std::string field;       // "site.json: /planner/plugin"; for a default: "(default)"
    bool from_site = false;
    bool is_default = false;  // the role's first choice (registration: the method used unless one is asked for)
    std::string problem;     // empty when the plugin is loaded and provides the role
};

class PatientRoles {
public:
    PatientRoles(const SiteConfig& site, const PluginRegistry& registry) : site_(site), registry_(registry) {}

    // What serves each role, for `trident plugins --site` and the logs.
    std::vector<RoleBinding> bindings() const;

    // `overrides` (a JSON object, e.g. from command-line options) is merged over the site's parameters.
    std::shared_ptr<VolumeSource> volumeSource(const std::string& overrides = "{}") const;
    std::shared_ptr<Planner> planner(const std::string& overrides = "{}") const;
    std::shared_ptr<Reporter> reporter(const std::string& overrides = "{}") const;
    std::shared_ptr<InstrumentModelSource> instrumentModel(const std::string& overrides = "{}") const;
    std::shared_ptr<PostopEvaluator> postopEvaluator(const std::string& overrides = "{}") const;

    // The registration methods the site offers that are loaded, in site order (the default first).
    std::vector<std::string> registrationMethods() const;
    // The method used unless one is asked for: the site's first, else fiducial_registration.
    std::string defaultRegistrationMethod() const;
    // The first method the site offers whose input kind (RegistrationMethod::inputKind) is `kind` ("points",
    // "trace"); a ConfigError naming `what` and each method offered with its kind when there is none.
    std::string registrationMethodFor(const std::string& kind, const std::string& what) const;
    // A method by plugin name ("": the default); a name the site does not offer is refused.
    std::shared_ptr<RegistrationMethod> registration(const std::string& plugin = "",
                                                     const std::string& overrides = "{}") const;
    // The limits every registration is held to (site keys, else the defaults).
    RegistrationLimits registrationLimits() const;

private:
    std::vector<DeviceSpec> registrationSpecs() const;
    template <class T>
    std::shared_ptr<T> create(PluginKind role, const std::optional<DeviceSpec>& spec, const std::string& overrides) const;
    template <class T>
    std::shared_ptr<T> create(PluginKind role, DeviceSpec spec, bool from_site, const std::string& overrides = "{}") const;

    const SiteConfig& site_;
    const PluginRegistry& registry_;
};

// Checks an accepted registration against the limits and the frames of its input: a fit beyond a
// limit, in other frames or not rigid is turned into a refusal (poor_fit, frame_mismatch, not_rigid)
// whose message names `method`. A refused result is returned as it is (with a message if it had none).
RegistrationResult enforceRegistrationPolicy(RegistrationResult result, const RegistrationInput& input,
                                             const std::string& method);

// The JSON of a registration as `trident register --json` prints it and a case's register step keeps
// it: the method's own report with "plugin", "method", "accepted", "transform" {from, to, matrix
// (16, row-major)} and "fre_rms_mm"; for a refusal "reason", "message" and "retouch", and no "transform".
Json registrationJson(const RegistrationResult& result, const std::string& plugin);

}  // namespace trident::kernel
