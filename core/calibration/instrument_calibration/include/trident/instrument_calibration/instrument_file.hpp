#pragma once
// The instrument model file that navigation loads (sdk/instrument.hpp's InstrumentModel):
//
//   {"name": "handpiece-A", "tool": "handpiece",
//    "tip_mm": [x, y, z],                  tool frame (eq. 13)
//    "axis": [x, y, z],                    tool frame, non-zero (stored unit; normalised on load)
//    "drill_model_to_tool": [16 numbers],  row-major 4x4 drill_model -> tool (R2, T2; eq. 20),
//                                          rigid (|R^T R - I| <= 1e-6, det R = +1, last row 0 0 0 1)
//    "drill_lengths_mm": [l, ...]}         effective lengths (> 0) of the calibrated ball drills,
//                                          short then long (then bending); may be empty
//
// Every key is required and unknown keys are errors; every error is a trident::ConfigError naming
// the file and the JSON path (e.g. "hp.json: /drill_model_to_tool/3").
#include <filesystem>
#include <optional>
#include <string>

#include "trident/config/json_reader.hpp"
#include "trident/sdk/instrument.hpp"

namespace trident::instrument_calibration {

struct AxisCalibration;
struct DrillCalibration;

InstrumentModel readInstrumentModel(const config::JsonReader& node);
InstrumentModel loadInstrumentFile(const std::filesystem::path& path);
config::Json toJson(const InstrumentModel& model);
// Writes the JSON (indented) and reads it back through the validation before returning; a file
// that cannot be written is a ConfigError naming it.
void saveInstrumentFile(const InstrumentModel& model, const std::filesystem::path& path);

// Builds a model from the calibrations: axis from `axis`; tip_mm the long drill's tip, or, when
// `mounted_drill_length_mm` is given, the replacement drill's tip of eq. 18; drill_lengths_mm
// {l1, l2}; drill_model_to_tool from `drill` (identity when absent), with the frames
// frames::kDrillModel -> `tool`.
InstrumentModel makeInstrumentModel(const std::string& name, const std::string& tool, const AxisCalibration& axis,
                                    const DrillCalibration* drill = nullptr,
                                    std::optional<double> mounted_drill_length_mm = std::nullopt);

}  // namespace trident::instrument_calibration
