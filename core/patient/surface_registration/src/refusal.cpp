#include "trident/surface_registration/refusal.hpp"

namespace trident::surface_registration {

std::string_view toString(TraceRefusalReason reason) {
    switch (reason) {
        case TraceRefusalReason::INVALID_INPUT: return "invalid_input";
        case TraceRefusalReason::NON_FINITE_INPUT: return "non_finite_input";
        case TraceRefusalReason::DUPLICATE_POINTS: return "duplicate_points";
        case TraceRefusalReason::TOO_FEW_POINTS: return "too_few_points";
        case TraceRefusalReason::TOO_FEW_LANDMARKS: return "too_few_landmarks";
        case TraceRefusalReason::COLLINEAR_LANDMARKS: return "collinear_landmarks";
        case TraceRefusalReason::NOT_CONVERGED: return "not_converged";
        case TraceRefusalReason::TOO_MANY_REJECTED: return "too_many_rejected";
        case TraceRefusalReason::POOR_FIT: return "poor_fit";
        case TraceRefusalReason::LANDMARK_MISMATCH: return "landmark_mismatch";
        case TraceRefusalReason::TOO_FEW_TEETH: return "too_few_teeth";
        case TraceRefusalReason::DEGENERATE: return "degenerate";
    }
    return "unknown";
}

}  // namespace trident::surface_registration
