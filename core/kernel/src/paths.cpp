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

}  // namespace trident::kernel
