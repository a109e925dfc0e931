// instrument_file: the calibrated instrument file of core/calibration/instrument_calibration (tip, axis, drill
// lengths, drill model geometry; `trident calibrate instrument` writes it) as an InstrumentModelSource.
// Parameters: {"tool": NAME} (optional: refuse a file for another tool).
#include "trident/instrument_calibration/instrument_file.hpp"
#include "trident/sdk/sdk.hpp"

namespace {

class InstrumentFile final : public trident::InstrumentModelSource {
public:
    void configure(const trident::PluginConfig& config) override {
        const trident::PluginParams params(config);
        params.root().expectObject({"tool"});
        tool_ = params.root().optionalString("tool").value_or("");
        where_ = params.root().where("tool");
        base_dir_ = config.base_dir;
    }

    trident::InstrumentModel load(const std::filesystem::path& path) override {
        const auto file = path.is_absolute() || base_dir_.empty() ? path : base_dir_ / path;
        auto model = trident::instrument_calibration::loadInstrumentFile(file);
        if (!tool_.empty() && model.tool != tool_) {
            throw trident::ConfigError(file.string() + ": /tool", "the instrument is calibrated on tool '" + model.tool +
                                                                      "'; this site's instrument_model expects '" + tool_ +
                                                                      "' (" + where_ + ")");
        }
        return model;
    }

private:
    std::string tool_, where_;
    std::filesystem::path base_dir_;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"instrument_file", "0.1.0",
                  "Calibrated instrument file: tip and axis on the tracked tool, drill lengths, drill model geometry"};
    d.factories.instrument_model = trident::makeFactory<trident::InstrumentModelSource, InstrumentFile>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
