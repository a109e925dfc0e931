#pragma once
// Finds, checks and loads plugins with Boost.DLL; creates plugin objects that keep their library loaded.
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "trident/sdk/plugin.hpp"

namespace boost::dll {
class shared_library;
}

namespace trident::kernel {

class PluginError : public Error {
public:
    using Error::Error;
};

struct LoadPolicy {
    // When non-empty, only plugins with these names are loaded; the rest are skipped (not refused).
    std::vector<std::string> only;
    // Expected SHA-256 (hex) per plugin name; a pinned file is hashed before it is loaded.
    std::map<std::string, std::string> pins;
    // Refuse every plugin that has no pin.
    bool pinned_only = false;
};

struct LoadedPlugin {
    PluginManifest manifest;
    std::vector<PluginKind> kinds;
    std::filesystem::path file;
    std::string sha256;  // filled when the plugin was pinned
    std::shared_ptr<boost::dll::shared_library> library;
    const PluginDescriptor* descriptor = nullptr;
};

struct RefusedPlugin {
    std::filesystem::path file;
    std::string reason;
};

class PluginRegistry {
public:
    PluginRegistry();
    ~PluginRegistry();
    PluginRegistry(const PluginRegistry&) = delete;
    PluginRegistry& operator=(const PluginRegistry&) = delete;

    // Scans each folder (non-recursively, files ending in .so, in name order; a folder given twice once) and
    // loads what passes.
    void scan(const std::vector<std::filesystem::path>& dirs, const LoadPolicy& policy = {});
    // Loads one file; returns false and records the reason when it is refused.
    bool load(const std::filesystem::path& file, const LoadPolicy& policy = {});

    const std::vector<LoadedPlugin>& loaded() const { return loaded_; }
    const std::vector<RefusedPlugin>& refused() const { return refused_; }
    const LoadedPlugin* find(const std::string& name) const;

    // Creates an object of a plugin; throws PluginError naming the plugin when it is not loaded,
    // does not provide the kind, or its factory throws.
    std::shared_ptr<TrackerDevice> createTracker(const std::string& plugin) const;
    std::shared_ptr<FrameSource> createFrameSource(const std::string& plugin) const;
    std::shared_ptr<VolumeSource> createVolumeSource(const std::string& plugin) const;
    std::shared_ptr<RegistrationMethod> createRegistration(const std::string& plugin) const;
    std::shared_ptr<InstrumentModelSource> createInstrumentModelSource(const std::string& plugin) const;
    std::shared_ptr<Planner> createPlanner(const std::string& plugin) const;
    std::shared_ptr<Reporter> createReporter(const std::string& plugin) const;
    std::shared_ptr<TrackingSink> createTrackingSink(const std::string& plugin) const;
    std::shared_ptr<PostopEvaluator> createPostopEvaluator(const std::string& plugin) const;

private:
    template <class T>
    std::shared_ptr<T> create(const std::string& plugin, PluginKind kind,
                              Factory<T> PluginFactories::*member) const;
    void refuse(const std::filesystem::path& file, std::string reason);

    std::vector<LoadedPlugin> loaded_;
    std::vector<RefusedPlugin> refused_;
};

}  // namespace trident::kernel
