// The locating tube's fiducial layout (core/patient/registration layout.cpp).
#include "fuzz_support.hpp"
#include "trident/registration/layout.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto file = trident::fuzz::writeFile("layout.json", trident::fuzz::asText(data, size));
    trident::fuzz::refusalsOnly([&] { (void)trident::registration::loadFiducialLayout(file); });
    return 0;
}
