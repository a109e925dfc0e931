#pragma once
// Plugin manifest, factories and the export macro every Trident plugin uses.
//
// A plugin is a shared library exporting two C symbols:
//   std::uint32_t trident_plugin_abi_version();               checked first, before any C++ type is touched
//   const trident::PluginDescriptor* trident_plugin_descriptor();
// TRIDENT_PLUGIN(fn) defines both from a function returning a PluginDescriptor.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "trident/sdk/evaluation.hpp"
#include "trident/sdk/image.hpp"
#include "trident/sdk/instrument.hpp"
#include "trident/sdk/planner.hpp"
#include "trident/sdk/registration.hpp"
#include "trident/sdk/reporter.hpp"
#include "trident/sdk/sink.hpp"
#include "trident/sdk/tracker.hpp"
#include "trident/sdk/version.hpp"
#include "trident/sdk/volume.hpp"

namespace trident {

enum class PluginKind { Tracker, FrameSource, VolumeSource, Registration, InstrumentModel, Planner, Reporter, TrackingSink,
                        PostopEvaluation };

constexpr std::string_view toString(PluginKind k) {
    switch (k) {
        case PluginKind::Tracker: return "tracker";
        case PluginKind::FrameSource: return "frame_source";
        case PluginKind::VolumeSource: return "volume_source";
        case PluginKind::Registration: return "registration";
        case PluginKind::InstrumentModel: return "instrument_model";
        case PluginKind::Planner: return "planner";
        case PluginKind::Reporter: return "reporter";
        case PluginKind::TrackingSink: return "tracking_sink";
        case PluginKind::PostopEvaluation: return "postop_evaluation";
    }
    return "unknown";
}

template <class T>
using Factory = std::function<std::unique_ptr<T>()>;

struct PluginFactories {
    Factory<TrackerDevice> tracker;
    Factory<FrameSource> frame_source;
    Factory<VolumeSource> volume_source;
    Factory<RegistrationMethod> registration;
    Factory<InstrumentModelSource> instrument_model;
    Factory<Planner> planner;
    Factory<Reporter> reporter;
    Factory<TrackingSink> tracking_sink;
    Factory<PostopEvaluator> postop_evaluation;
};

struct PluginManifest {
    std::string name;         // unique; what a site config names
    std::string version;      // the plugin's own version
    std::string description;  // one line
    std::uint32_t abi_version = kPluginAbiVersion;
};

struct PluginDescriptor {
    PluginManifest manifest;
    PluginFactories factories;

    // The kinds this plugin provides, from the factories it fills.
    std::vector<PluginKind> kinds() const {
        std::vector<PluginKind> k;
        if (factories.tracker) k.push_back(PluginKind::Tracker);
        if (factories.frame_source) k.push_back(PluginKind::FrameSource);
        if (factories.volume_source) k.push_back(PluginKind::VolumeSource);
        if (factories.registration) k.push_back(PluginKind::Registration);
        if (factories.instrument_model) k.push_back(PluginKind::InstrumentModel);
        if (factories.planner) k.push_back(PluginKind::Planner);
        if (factories.reporter) k.push_back(PluginKind::Reporter);
        if (factories.tracking_sink) k.push_back(PluginKind::TrackingSink);
        if (factories.postop_evaluation) k.push_back(PluginKind::PostopEvaluation);
        return k;
    }
};

// Factory for a concrete class with a default constructor.
template <class Interface, class Concrete>
Factory<Interface> makeFactory() {
    return [] { return std::unique_ptr<Interface>(std::make_unique<Concrete>()); };
}

inline constexpr const char* kAbiSymbol = "trident_plugin_abi_version";
inline constexpr const char* kDescriptorSymbol = "trident_plugin_descriptor";

}  // namespace trident

#define TRIDENT_PLUGIN_EXPORT __attribute__((visibility("default")))

#define TRIDENT_PLUGIN(DESCRIPTOR_FUNCTION)                                                       \
    extern "C" TRIDENT_PLUGIN_EXPORT std::uint32_t trident_plugin_abi_version() {                 \
        return ::trident::kPluginAbiVersion;                                                      \
    }                                                                                             \
    extern "C" TRIDENT_PLUGIN_EXPORT const ::trident::PluginDescriptor* trident_plugin_descriptor() { \
        static const ::trident::PluginDescriptor descriptor = DESCRIPTOR_FUNCTION();              \
        return &descriptor;                                                                       \
    }
