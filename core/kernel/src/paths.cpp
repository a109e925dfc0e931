#include "trident/kernel/paths.hpp"

namespace trident::kernel {

std::filesystem::path executableDir() {
    std::error_code ec;
    auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) return std::filesystem::current_path();
    return exe.parent_path();
}

std::filesystem::path bundledPluginDir() {
    return (executableDir() / ".." / "lib" / "trident" / "plugins").lexically_normal();
}

std::filesystem::path resourceDir() {
    const auto installed = (executableDir() / ".." / "share" / "trident").lexically_normal();
    if (std::filesystem::is_directory(installed / "implants")) return installed;
    return TRIDENT_SOURCE_RESOURCE_DIR;
}

}  // namespace trident::kernel
