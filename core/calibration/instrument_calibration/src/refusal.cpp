#include "trident/instrument_calibration/refusal.hpp"

#include <sstream>

namespace trident::instrument_calibration {

std::string_view toString(RefusalReason reason) {
    switch (reason) {
        case RefusalReason::TOO_FEW_SAMPLES: return "too_few_samples";
        case RefusalReason::SMALL_ROTATION_SPREAD: return "small_rotation_spread";
        case RefusalReason::RANK_DEFICIENT: return "rank_deficient";
        case RefusalReason::NON_FINITE_INPUT: return "non_finite_input";
        case RefusalReason::INVALID_INPUT: return "invalid_input";
    }
    return "unknown";
}

CalibrationRefused::CalibrationRefused(RefusalReason reason, const std::string& message, double measured,
                                       double required)
    : Error(message), reason_(reason), measured_(measured), required_(required) {}

std::string formatNumber(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

}  // namespace trident::instrument_calibration
