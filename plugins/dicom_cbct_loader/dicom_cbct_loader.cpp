// dicom_cbct_loader: DICOM CT/CBCT series (core/patient/dicom) as a volume source.
// Parameters: {"series_uid": "" (the only or largest series), "resample": true, "slice_spacing_mm": 0}.
#include "trident/dicom/series.hpp"
#include "trident/sdk/sdk.hpp"

namespace {

class DicomCbctLoader final : public trident::VolumeSource {
public:
    void configure(const trident::PluginConfig& config) override {
        const trident::PluginParams params(config);
        const auto& root = params.root();
        root.expectObject({"series_uid", "resample", "slice_spacing_mm"});
        series_uid_ = root.optionalString("series_uid").value_or("");
        options_.allow_resample = root.optionalBool("resample", true);
        options_.slice_spacing_mm = root.optionalNumber("slice_spacing_mm", 0.0, 0.0, 100.0);
        base_dir_ = config.base_dir;
    }

    trident::Volume load(const std::filesystem::path& path) override {
        const auto p = path.is_absolute() || base_dir_.empty() ? path : base_dir_ / path;
        return trident::dicom::loadSeries(p, series_uid_, options_);
    }

private:
    std::string series_uid_;
    trident::dicom::LoadOptions options_;
    std::filesystem::path base_dir_;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"dicom_cbct_loader", "0.1.0",
                  "DICOM CT/CBCT series (DCMTK) as a regular LPS volume in HU; tilt and uneven spacing resampled"};
    d.factories.volume_source = trident::makeFactory<trident::VolumeSource, DicomCbctLoader>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
