// PLUS sequence files (core/platform/igt sequence_file.cpp, tracking_sequence.cpp): the header and frame fields,
// then the poses of the first transform it names, relative to the tracker and to another tool.
#include "fuzz_support.hpp"
#include "trident/igt/sequence_file.hpp"
#include "trident/igt/tracking_sequence.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace igt = trident::igt;
    const auto file = trident::fuzz::writeFile("sequence.mha", trident::fuzz::asText(data, size));
    std::vector<std::string> names;
    trident::fuzz::refusalsOnly([&] { names = igt::readSequence(file).transformNames(); });
    if (names.empty()) return 0;
    trident::fuzz::refusalsOnly([&] { (void)igt::readToolPoses(file, names.front()).summary(); });
    if (names.size() > 1) {
        igt::ToolPoseOptions options;
        options.reference = names.back().substr(0, names.back().find("To"));
        trident::fuzz::refusalsOnly([&] { (void)igt::readToolPoses(file, names.front().substr(0, names.front().find("To")), options); });
    }
    return 0;
}
