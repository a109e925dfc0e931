#include "trident/kernel/paths.hpp"

namespace trident::kernel {

std::filesystem::path executableDir() {
    std::error_code ec;
    auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) return std::filesystem::current_path();
    return exe.parent_path();
}

std::filesystem::path bundledPluginDir() {
    const auto beside = (executableDir() / ".." / "lib" / "trident" / "plugins").lexically_normal();
    std::error_code ec;
    if (std::filesystem::is_directory(beside, ec)) return beside;
    return TRIDENT_BUILD_PLUGIN_DIR;  // a program of the build tree outside bin/ (the tests)
}

std::filesystem::path resourceDir() {
    const auto installed = (executableDir() / ".." / "share" / "trident").lexically_normal();
    if (std::filesystem::is_directory(installed / "implants")) return installed;
    return TRIDENT_SOURCE_RESOURCE_DIR;
}

}  // namespace trident::kernel
