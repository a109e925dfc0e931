// One DICOM file (core/patient/dicom): scanned alone (headers and HU range), then loaded as a one-file series.
#include "fuzz_support.hpp"
#include "trident/dicom/series.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace dicom = trident::dicom;
    const auto file = trident::fuzz::writeFile("dicom/slice.dcm", trident::fuzz::asText(data, size));
    trident::fuzz::refusalsOnly([&] { (void)dicom::toJson(dicom::scan(file)).dump(); });
    trident::fuzz::refusalsOnly([&] { (void)dicom::loadSeries(file.parent_path()); });
    return 0;
}
