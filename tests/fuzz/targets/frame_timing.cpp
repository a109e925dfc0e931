// Frame folders' timing.csv (core/platform/frame_io frame_folder.cpp loadTiming), and a triplet read with it: the
// cameras of the first frame in the file get a 2x2 image each, so that readTriplet takes their rows
// (trigger index, timestamp) rather than refusing a frame that is not there.
#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "trident/frame_io/frame_folder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace fio = trident::frame_io;
    trident::fuzz::TempDir::clear();
    const auto dir = trident::fuzz::TempDir::path() / "frames";
    trident::fuzz::writeFile("frames/timing.csv", trident::fuzz::asText(data, size));
    std::optional<fio::FrameTiming> timing;
    trident::fuzz::refusalsOnly([&] { timing = fio::loadTiming(dir); });
    if (!timing || timing->empty()) return 0;
    const auto index = timing->begin()->first.first;
    std::vector<std::string> cameras = {"left", "middle", "right"};
    for (const auto& [key, row] : *timing) {
        if (key.first != index || cameras.size() >= 6) continue;
        const auto& cam = key.second;
        // Only names that stay a file in the folder (no '/', no "..").
        if (cam.size() > 32 || !std::all_of(cam.begin(), cam.end(), [](char c) {
                return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
            }))
            continue;
        if (std::find(cameras.begin(), cameras.end(), cam) == cameras.end()) cameras.push_back(cam);
    }
    trident::Image image;
    image.width = 2;
    image.height = 2;
    image.bytes.assign(4, 0x80);
    for (const auto& cam : cameras) trident::fuzz::refusalsOnly([&] { fio::writeImage(fio::framePath(dir, index, cam), image); });
    trident::fuzz::refusalsOnly([&] { (void)fio::readTriplet(dir, index, cameras, {}, timing); });
    return 0;
}
