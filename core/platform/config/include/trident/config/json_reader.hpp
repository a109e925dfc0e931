#pragma once
// Validated reading of JSON configuration files: the SDK's ParamReader (trident/sdk/params.hpp) under
// the names the core libraries use, and reading a file.
#include <filesystem>
#include <string>

#include "trident/sdk/params.hpp"

namespace trident::config {

using Json = trident::Json;
using JsonReader = trident::ParamReader;
using trident::parseJson;

// Reads and parses a file; a missing or unreadable file is a ConfigError naming it.
Json readJsonFile(const std::filesystem::path& path);

// Short description of a JSON value's type and content, for messages: `a string ("fast")`.
inline std::string describe(const Json& value) { return describeJson(value); }

// A point or direction as the files write it, [x, y, z] (what JsonReader::requiredVector3 reads).
inline Json jsonVector(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

}  // namespace trident::config
