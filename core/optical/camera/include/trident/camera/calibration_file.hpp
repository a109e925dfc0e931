#pragma once
// Camera calibration files (BRIEF section 4):
//   {"world": "middle", "cameras": [{"name": "left"|"middle"|"right", "image_size": [w, h],
//     "K": [9, row-major], "dist": [k1, k2, p1, p2, k3], "R": [9, row-major], "t": [3, mm]}, ...]}
// with x_cam = R X_world + t. Validation errors are trident::ConfigError naming the file and the
// JSON path (e.g. "cal.json: /cameras/0/K/8: ..."): unknown keys, wrong sizes, non-finite or
// non-number values, non-orthonormal R or det(R) = -1, bad K, unknown or duplicate names,
// non-positive image size, missing middle camera or a middle camera that is not R = I, t = 0.
#include <filesystem>
#include <string>
#include <string_view>

#include "trident/camera/rig.hpp"
#include "trident/config/json_reader.hpp"

namespace trident::camera {

CameraRig readCalibration(const config::JsonReader& root);
CameraRig parseCalibration(std::string_view json_text, const std::string& source);
CameraRig loadCalibration(const std::filesystem::path& path);

config::Json toJson(const CameraRig& rig);
// Validates (as on load) then writes; a rig that would not load back is refused with ConfigError.
void saveCalibration(const CameraRig& rig, const std::filesystem::path& path);

}  // namespace trident::camera
