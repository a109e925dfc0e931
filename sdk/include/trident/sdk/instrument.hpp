#pragma once
// Instrument models: where the drill tip and axis are relative to the tracked tool.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "trident/sdk/config.hpp"
#include "trident/sdk/frames.hpp"

namespace trident {

struct InstrumentModel {
    std::string name;
    std::string tool;                                      // tracked tool carrying the instrument
    Eigen::Vector3d tip_mm = Eigen::Vector3d::Zero();      // tool frame (eq. 13)
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();       // tool frame, unit, towards the tip (eq. 17)
    RigidTransform drill_model_to_tool;  // drill_model -> <tool name>, eq. 20
    std::vector<double> drill_lengths_mm;
};

class InstrumentModelSource {
public:
    virtual ~InstrumentModelSource() = default;
    virtual void configure(const PluginConfig& config) = 0;
    virtual InstrumentModel load(const std::filesystem::path& path) = 0;
};

}  // namespace trident
