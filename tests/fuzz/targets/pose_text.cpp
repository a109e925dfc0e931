// Pose text files (core/calibration/instrument_calibration pose_io.cpp): one 4x4 matrix a file, read alone and as a folder.
#include "fuzz_support.hpp"
#include "trident/instrument_calibration/pose_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace ic = trident::instrument_calibration;
    const auto file = trident::fuzz::writeFile("poses/0001.txt", trident::fuzz::asText(data, size));
    trident::fuzz::refusalsOnly([&] { (void)ic::readPoseTextFile(file); });
    trident::fuzz::refusalsOnly([&] { (void)ic::readPoses(file.parent_path()); });
    return 0;
}
