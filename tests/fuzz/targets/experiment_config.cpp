// Simulated experiment configuration (core/simulator/experiment config.cpp).
#include "fuzz_support.hpp"
#include "trident/experiment/experiment.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    trident::fuzz::refusalsOnly([&] {
        const auto json = trident::config::parseJson(trident::fuzz::asText(data, size), "experiment.json");
        (void)trident::experiment::readConfig(trident::config::JsonReader(json, "experiment.json"));
    });
    return 0;
}
