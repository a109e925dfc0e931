#pragma once
// Where the running binary and its plugins live.
#include <filesystem>
#include <vector>

namespace trident::kernel {

// Folder of the running executable (from /proc/self/exe).
std::filesystem::path executableDir();
// The plugin folder beside the binary: <bin>/../lib/trident/plugins (build tree and install alike); for
// a program of the build tree elsewhere (a test), the build tree's plugin folder.
std::filesystem::path bundledPluginDir();
// The resources (sites, tools, implant library, fiducial layouts): <bin>/../share/trident when installed,
// else the source tree's resources/ (a build tree).
std::filesystem::path resourceDir();

}  // namespace trident::kernel
