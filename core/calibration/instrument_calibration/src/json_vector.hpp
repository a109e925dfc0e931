#pragma once
// A 3-vector as a JSON array, for the instrument file and the calibration results.
#include <Eigen/Core>

#include "trident/config/json_reader.hpp"

namespace trident::instrument_calibration::detail {

inline config::Json jsonVector(const Eigen::Vector3d& v) { return config::Json::array({v.x(), v.y(), v.z()}); }

}  // namespace trident::instrument_calibration::detail
