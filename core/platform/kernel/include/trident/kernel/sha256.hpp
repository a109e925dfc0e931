#pragma once
// SHA-256 of a file, for plugin pinning.
#include <filesystem>
#include <string>

namespace trident::kernel {

// Lower-case hex digest; throws trident::Error when the file cannot be read.
std::string sha256File(const std::filesystem::path& path);
std::string sha256Hex(const std::string& data);

}  // namespace trident::kernel
