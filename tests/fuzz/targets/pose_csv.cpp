// Pose CSV files (core/calibration/instrument_calibration pose_io.cpp): 16 values a row.
#include "fuzz_support.hpp"
#include "trident/instrument_calibration/pose_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto file = trident::fuzz::writeFile("poses.csv", trident::fuzz::asText(data, size));
    trident::fuzz::refusalsOnly([&] { (void)trident::instrument_calibration::readPoses(file); });
    return 0;
}
