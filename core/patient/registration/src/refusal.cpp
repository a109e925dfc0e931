#include "trident/registration/refusal.hpp"

#include <cmath>
#include <sstream>

namespace trident::registration {

std::string_view toString(RefusalReason reason) {
    switch (reason) {
        case RefusalReason::TOO_FEW_POINTS: return "too_few_points";
        case RefusalReason::COUNT_MISMATCH: return "count_mismatch";
        case RefusalReason::NON_FINITE_INPUT: return "non_finite_input";
        case RefusalReason::COLLINEAR: return "collinear";
        case RefusalReason::NO_CORRESPONDENCE: return "no_correspondence";
        case RefusalReason::AMBIGUOUS: return "ambiguous";
        case RefusalReason::OUTLIER: return "outlier";
        case RefusalReason::POOR_FIT: return "poor_fit";
        case RefusalReason::WRONG_ORDER: return "wrong_order";
        case RefusalReason::INVALID_INPUT: return "invalid_input";
    }
    return "unknown";
}

std::string formatNumber(double v) {
    std::ostringstream s;
    if (std::isfinite(v) && std::abs(v) >= 1e-3) v = std::round(v * 1000.0) / 1000.0;
    s.precision(4);
    s << v;
    return s.str();
}

std::string formatPoint(double x, double y, double z) {
    std::ostringstream s;
    s << '(' << formatNumber(x) << ", " << formatNumber(y) << ", " << formatNumber(z) << ')';
    return s.str();
}

}  // namespace trident::registration
