// Registration point lists (core/patient/registration point_io.cpp): the CSV file, and its first line as a
// command-line point ("x,y,z").
#include "fuzz_support.hpp"
#include "trident/registration/point_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace reg = trident::registration;
    const auto text = trident::fuzz::asText(data, size);
    const auto file = trident::fuzz::writeFile("points.csv", text);
    trident::fuzz::refusalsOnly([&] { (void)reg::readPointsCsv(file); });
    trident::fuzz::refusalsOnly([&] { (void)reg::parsePoint(std::string(text.substr(0, text.find('\n'))), "--target"); });
    return 0;
}
