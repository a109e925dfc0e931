#pragma once
// Numbers in the calibration reports and messages.
#include <sstream>
#include <string>

namespace trident::camera_calibration::detail {

// Fixed-point with `precision` decimals.
inline std::string fmt(double v, int precision = 3) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(precision);
    s << v;
    return s.str();
}

}  // namespace trident::camera_calibration::detail
