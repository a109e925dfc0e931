// Tool definition files (core/platform/config tool_file.cpp, through readJsonFile / parseJson / JsonReader).
#include "fuzz_support.hpp"
#include "trident/config/tool_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto file = trident::fuzz::writeFile("tool.json", trident::fuzz::asText(data, size));
    trident::fuzz::refusalsOnly([&] {
        const auto tool = trident::config::loadToolFile(file);
        (void)trident::config::toJson(tool).dump();
    });
    return 0;
}
