// Frame folders' images (core/platform/frame_io frame_folder.cpp): one file as NNNNNN_middle.png, listed and read
// as a triplet (with an expected size) and alone.
#include "fuzz_support.hpp"
#include "trident/frame_io/frame_folder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace fio = trident::frame_io;
    const auto dir = trident::fuzz::TempDir::path() / "frames";
    const auto file = trident::fuzz::writeFile("frames/000007_middle.png", trident::fuzz::asText(data, size));
    trident::fuzz::refusalsOnly([&] { (void)fio::readImage(file); });
    trident::fuzz::refusalsOnly([&] {
        for (auto index : fio::listFrameIndices(dir))
            (void)fio::readTriplet(dir, index, {"left", "middle", "right"}, {{"middle", {640, 480}}});
    });
    return 0;
}
