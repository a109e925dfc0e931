#pragma once
// How the calibrations refuse: every refusal is a CalibrationRefused exception (a trident::Error)
// whose what() is a complete sentence for the user and whose reason() lets a caller react
// (e.g. a GUI asking for more poses). Input files that cannot be read or parsed throw
// trident::ConfigError naming the file and line instead (see pose_io.hpp).
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>

#include "trident/sdk/errors.hpp"

namespace trident::instrument_calibration {

enum class RefusalReason {
    TOO_FEW_SAMPLES,        // measured = samples given (or left after rejection), required = minimum
    SMALL_ROTATION_SPREAD,  // measured = spread in degrees, required = minimum in degrees
    RANK_DEFICIENT,         // measured = smallest / largest singular value, required = tolerance
    NON_FINITE_INPUT,       // a NaN or infinite value; measured = index of the first such sample
    INVALID_INPUT,          // anything else wrong with the input (non-rigid pose, l2 <= l1, ...)
};

std::string_view toString(RefusalReason reason);

class CalibrationRefused : public Error {
public:
    CalibrationRefused(RefusalReason reason, const std::string& message,
                       double measured = std::numeric_limits<double>::quiet_NaN(),
                       double required = std::numeric_limits<double>::quiet_NaN());

    RefusalReason reason() const noexcept { return reason_; }
    // The measured quantity and the limit it failed (NaN where not applicable), see RefusalReason.
    double measured() const noexcept { return measured_; }
    double required() const noexcept { return required_; }

private:
    RefusalReason reason_;
    double measured_;
    double required_;
};

// A number as the messages print it (ostream default format).
std::string formatNumber(double v);

}  // namespace trident::instrument_calibration
