#pragma once
// Tracking sinks: consumers of the live tracking stream, such as network streaming to other IGT
// software or recording to a file. The shell hands every frame to every sink of the site.
#include <string>
#include <vector>

#include "trident/sdk/config.hpp"
#include "trident/sdk/tool.hpp"
#include "trident/sdk/tracker.hpp"

namespace trident {

class TrackingSink {
public:
    virtual ~TrackingSink() = default;

    // Called once before start() with the site's tools; throws ConfigError naming the field.
    virtual void configure(const PluginConfig& config, const std::vector<ToolDefinition>& tools) = 0;
    virtual void start() = 0;
    virtual void stop() = 0;
    // Called on the tracking thread for every frame. Must return quickly: never block on I/O or on a
    // slow consumer (queue, drop and count instead).
    virtual void consume(const TrackingFrame& frame) = 0;
    // One line for the shell's status output (clients, frames sent, frames dropped); may be empty.
    virtual std::string statusLine() const { return {}; }
};

}  // namespace trident
