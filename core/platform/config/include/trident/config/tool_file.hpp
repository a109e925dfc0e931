#pragma once
// Tool (marker template) definition files, BRIEF section 4.
#include <filesystem>

#include "trident/config/json_reader.hpp"
#include "trident/sdk/tool.hpp"

namespace trident::config {

// Reads and validates a tool definition node: >= 3 distinct, non-collinear markers, a non-zero axis.
ToolDefinition readToolDefinition(const JsonReader& node);
ToolDefinition loadToolFile(const std::filesystem::path& path);
Json toJson(const ToolDefinition& tool);

}  // namespace trident::config
