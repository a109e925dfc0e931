#include "trident/kernel/plugin_registry.hpp"

#include <algorithm>
#include <array>
#include <boost/dll/shared_library.hpp>
#include <fstream>

#include "trident/kernel/sha256.hpp"

namespace trident::kernel {
namespace fs = std::filesystem;

namespace {

bool hasElfHeader(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::array<char, 4> magic{};
    in.read(magic.data(), magic.size());
    return in.gcount() == 4 && magic[0] == 0x7f && magic[1] == 'E' && magic[2] == 'L' && magic[3] == 'F';
}

std::string kindsText(const std::vector<PluginKind>& kinds) {
    std::string s;
    for (auto k : kinds) s += (s.empty() ? "" : ", ") + std::string(toString(k));
    return s;
}

}  // namespace

PluginRegistry::PluginRegistry() = default;
PluginRegistry::~PluginRegistry() = default;

void PluginRegistry::refuse(const fs::path& file, std::string reason) {
    refused_.push_back({file, std::move(reason)});
}

void PluginRegistry::scan(const std::vector<fs::path>& dirs, const LoadPolicy& policy) {
    std::vector<fs::path> scanned;
    for (const auto& dir : dirs) {
        std::error_code ec;
        if (!fs::is_directory(dir, ec)) continue;
        // A folder named twice (a site listing the bundled folder) is scanned once.
        const auto canonical = fs::weakly_canonical(dir, ec);
        if (std::find(scanned.begin(), scanned.end(), canonical) != scanned.end()) continue;
        scanned.push_back(canonical);
        std::vector<fs::path> files;
        for (const auto& entry : fs::directory_iterator(dir, ec)) {
            if (entry.path().extension() == ".so") files.push_back(entry.path());
        }
        std::sort(files.begin(), files.end());
        for (const auto& f : files) load(f, policy);
    }
}

bool PluginRegistry::load(const fs::path& file, const LoadPolicy& policy) {
    const std::string stem = file.stem().string();
    if (!policy.only.empty() && std::find(policy.only.begin(), policy.only.end(), stem) == policy.only.end())
        return false;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
        refuse(file, "not a regular file");
        return false;
    }
    if (!hasElfHeader(file)) {
        refuse(file, "not a shared library (no ELF header)");
        return false;
    }
    if (const LoadedPlugin* other = find(stem)) {
        refuse(file, "duplicate plugin name '" + stem + "': already loaded from " + other->file.string());
        return false;
    }
    std::string digest;
    const auto pin = policy.pins.find(stem);
    if (pin != policy.pins.end()) {
        digest = sha256File(file);
        if (digest != pin->second) {
            refuse(file, "SHA-256 mismatch: the site pins " + pin->second + ", the file has " + digest +
                             "; not loaded");
            return false;
        }
    } else if (policy.pinned_only) {
        refuse(file, "not pinned by the site configuration (pinned_only is set); not loaded");
        return false;
    }

    auto library = std::make_shared<boost::dll::shared_library>();
    try {
        library->load(file, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
    } catch (const std::exception& e) {
        refuse(file, std::string("cannot be loaded as a shared library: ") + e.what());
        return false;
    }
    if (!library->has(kAbiSymbol) || !library->has(kDescriptorSymbol)) {
        refuse(file, std::string("not a Trident plugin: entry points ") + kAbiSymbol + " and " +
                         kDescriptorSymbol + " are missing");
        return false;
    }
    const std::uint32_t abi = library->get<std::uint32_t()>(kAbiSymbol)();
    if (abi != kPluginAbiVersion) {
        refuse(file, "plugin ABI version " + std::to_string(abi) + ", this Trident expects " +
                         std::to_string(kPluginAbiVersion) + "; rebuild the plugin against SDK " + kSdkVersion);
        return false;
    }
    const PluginDescriptor* descriptor = nullptr;
    try {
        descriptor = library->get<const PluginDescriptor*()>(kDescriptorSymbol)();
    } catch (const std::exception& e) {
        refuse(file, std::string("the plugin's descriptor threw: ") + e.what());
        return false;
    } catch (...) {
        refuse(file, "the plugin's descriptor threw a non-standard exception");
        return false;
    }
    if (!descriptor) {
        refuse(file, "the plugin's descriptor is null");
        return false;
    }
    const PluginManifest& m = descriptor->manifest;
    if (m.abi_version != kPluginAbiVersion) {
        refuse(file, "manifest ABI version " + std::to_string(m.abi_version) + " differs from " +
                         std::to_string(kPluginAbiVersion));
        return false;
    }
    if (m.name != stem) {
        refuse(file, "manifest name '" + m.name + "' does not match the file name '" + stem + ".so'");
        return false;
    }
    if (m.version.empty()) {
        refuse(file, "manifest has no version");
        return false;
    }
    const auto kinds = descriptor->kinds();
    if (kinds.empty()) {
        refuse(file, "the plugin provides no factory of any kind");
        return false;
    }
    loaded_.push_back({m, kinds, file, digest, std::move(library), descriptor});
    return true;
}

const LoadedPlugin* PluginRegistry::find(const std::string& name) const {
    for (const auto& p : loaded_) {
        if (p.manifest.name == name) return &p;
    }
    return nullptr;
}

template <class T>
std::shared_ptr<T> PluginRegistry::create(const std::string& plugin, PluginKind kind,
                                          Factory<T> PluginFactories::*member) const {
    const LoadedPlugin* p = find(plugin);
    if (!p) {
        std::string why = "plugin '" + plugin + "' is not loaded";
        for (const auto& r : refused_) {
            if (r.file.stem().string() == plugin) why += " (" + r.file.string() + " was refused: " + r.reason + ")";
        }
        throw PluginError(why);
    }
    const auto& factory = p->descriptor->factories.*member;
    if (!factory) {
        throw PluginError("plugin '" + plugin + "' provides no " + std::string(toString(kind)) +
                          " (it provides: " + kindsText(p->kinds) + ")");
    }
    std::unique_ptr<T> object;
    try {
        object = factory();
    } catch (const std::exception& e) {
        throw PluginError("plugin '" + plugin + "' failed to create its " + std::string(toString(kind)) + ": " +
                          e.what());
    }
    if (!object) throw PluginError("plugin '" + plugin + "' returned no " + std::string(toString(kind)));
    auto library = p->library;  // the object's code lives in the library: keep it loaded
    return std::shared_ptr<T>(object.release(), [library](T* o) { delete o; });
}

std::shared_ptr<TrackerDevice> PluginRegistry::createTracker(const std::string& plugin) const {
    return create(plugin, PluginKind::Tracker, &PluginFactories::tracker);
}
std::shared_ptr<FrameSource> PluginRegistry::createFrameSource(const std::string& plugin) const {
    return create(plugin, PluginKind::FrameSource, &PluginFactories::frame_source);
}
std::shared_ptr<VolumeSource> PluginRegistry::createVolumeSource(const std::string& plugin) const {
    return create(plugin, PluginKind::VolumeSource, &PluginFactories::volume_source);
}
std::shared_ptr<RegistrationMethod> PluginRegistry::createRegistration(const std::string& plugin) const {
    return create(plugin, PluginKind::Registration, &PluginFactories::registration);
}
std::shared_ptr<InstrumentModelSource> PluginRegistry::createInstrumentModelSource(const std::string& plugin) const {
    return create(plugin, PluginKind::InstrumentModel, &PluginFactories::instrument_model);
}
std::shared_ptr<Planner> PluginRegistry::createPlanner(const std::string& plugin) const {
    return create(plugin, PluginKind::Planner, &PluginFactories::planner);
}
std::shared_ptr<Reporter> PluginRegistry::createReporter(const std::string& plugin) const {
    return create(plugin, PluginKind::Reporter, &PluginFactories::reporter);
}

std::shared_ptr<TrackingSink> PluginRegistry::createTrackingSink(const std::string& plugin) const {
    return create(plugin, PluginKind::TrackingSink, &PluginFactories::tracking_sink);
}

std::shared_ptr<PostopEvaluator> PluginRegistry::createPostopEvaluator(const std::string& plugin) const {
    return create(plugin, PluginKind::PostopEvaluation, &PluginFactories::postop_evaluation);
}

}  // namespace trident::kernel
