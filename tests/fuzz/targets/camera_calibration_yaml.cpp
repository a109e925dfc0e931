// Camera calibration files, OpenCV YAML (core/calibration/camera_calibration opencv_yaml.cpp, cv::FileStorage).
#include "fuzz_support.hpp"
#include "trident/camera_calibration/calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto file = trident::fuzz::writeFile("cal.yaml", trident::fuzz::asText(data, size));
    trident::fuzz::refusalsOnly([&] { (void)trident::camera_calibration::loadOpenCvYaml(file); });
    return 0;
}
