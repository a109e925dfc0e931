#pragma once
// Volume (patient image) sources.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "trident/sdk/config.hpp"

namespace trident {

// A scalar volume in the patient (LPS) frame: x_lps = origin + direction * diag(spacing) * ijk.
struct Volume {
    std::string series_uid;
    std::string modality;
    Eigen::Vector3i dims = Eigen::Vector3i::Zero();
    Eigen::Vector3d spacing = Eigen::Vector3d::Ones();  // mm
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();   // mm
    Eigen::Matrix3d direction = Eigen::Matrix3d::Identity();
    std::vector<std::int16_t> voxels;  // Hounsfield units, i fastest
    std::vector<std::string> warnings;
};

class VolumeSource {
public:
    virtual ~VolumeSource() = default;
    virtual void configure(const PluginConfig& config) = 0;
    // Loads the series at `path` (a folder or a file); throws ConfigError naming the file on bad input.
    virtual Volume load(const std::filesystem::path& path) = 0;
};

}  // namespace trident
