#pragma once
// What the shell hands a plugin object when it configures it.
#include <filesystem>
#include <string>
#include <vector>

#include "trident/sdk/tool.hpp"

namespace trident {

struct PluginConfig {
    // The object's parameters as JSON text ("{}" when the site gives none).
    std::string params_json = "{}";
    // Where the parameters came from, for error messages: the file and the JSON pointer of the
    // parameters in it ("site.json", "/tracker/params").
    std::string source;
    std::string pointer;
    // Folder against which relative paths in the parameters are resolved.
    std::filesystem::path base_dir;
    // The site's tool definitions (a simulator renders them; a tracker identifies them).
    std::vector<ToolDefinition> tools;

    // "site.json: /tracker/params", or with a child key appended.
    std::string where(const std::string& key = "") const {
        return source + ": " + pointer + (key.empty() ? "" : "/" + key);
    }
};

}  // namespace trident
