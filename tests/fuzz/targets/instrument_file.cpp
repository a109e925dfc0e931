// Instrument model files (core/calibration/instrument_calibration instrument_file.cpp).
#include "fuzz_support.hpp"
#include "trident/instrument_calibration/instrument_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    trident::fuzz::refusalsOnly([&] {
        const auto json = trident::config::parseJson(trident::fuzz::asText(data, size), "instrument.json");
        (void)trident::instrument_calibration::readInstrumentModel(trident::config::JsonReader(json, "instrument.json"));
    });
    return 0;
}
