// A DICOM series folder (core/patient/dicom): the input holds up to 8 files (split at kFileSeparator), written
// as a folder, scanned, and its largest series loaded with and without resampling.
#include "fuzz_support.hpp"
#include "trident/dicom/series.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace dicom = trident::dicom;
    trident::fuzz::TempDir::clear();
    const auto files = trident::fuzz::splitFiles(trident::fuzz::asText(data, size), 8);
    for (std::size_t i = 0; i < files.size(); ++i)
        trident::fuzz::writeFile("series/" + std::to_string(i) + ".dcm", files[i]);
    const auto dir = trident::fuzz::TempDir::path() / "series";
    trident::fuzz::refusalsOnly([&] { (void)dicom::toJson(dicom::scan(dir, {.read_pixels = false})).dump(); });
    trident::fuzz::refusalsOnly([&] { (void)dicom::loadSeries(dir); });
    trident::fuzz::refusalsOnly([&] { (void)dicom::loadSeries(dir, "", {.allow_resample = false}); });
    return 0;
}
