// Camera calibration files, JSON (core/optical/camera calibration_file.cpp); what loads is written and read back.
#include "fuzz_support.hpp"
#include "trident/camera/calibration_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    trident::fuzz::refusalsOnly([&] {
        const auto rig = trident::camera::parseCalibration(trident::fuzz::asText(data, size), "cal.json");
        const auto round = trident::camera::parseCalibration(trident::camera::toJson(rig).dump(), "round-trip");
        if (round.cameras.size() != rig.cameras.size()) __builtin_trap();  // what was read must write back
    });
    return 0;
}
