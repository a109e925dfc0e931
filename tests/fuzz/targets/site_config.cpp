// The site configuration (core/platform/kernel loadSiteConfig). The site file is written to <tmp>/sites/ beside a
// copy of resources/tools, so the in-tree sites' relative tool paths resolve as they do in the tree.
#include "fuzz_support.hpp"
#include "trident/kernel/site_config.hpp"

namespace {
void copyTools() {
    static const bool copied = [] {
        std::error_code ec;
        std::filesystem::create_directories(trident::fuzz::TempDir::path() / "tools", ec);
        std::filesystem::copy(std::filesystem::path(TRIDENT_SOURCE_DIR) / "resources" / "tools",
                              trident::fuzz::TempDir::path() / "tools", std::filesystem::copy_options::overwrite_existing, ec);
        return true;
    }();
    (void)copied;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    copyTools();
    const auto file = trident::fuzz::writeFile("sites/site.json", trident::fuzz::asText(data, size));
    trident::fuzz::refusalsOnly([&] { (void)trident::kernel::loadSiteConfig(file); });
    return 0;
}
