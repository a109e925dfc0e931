#include "trident/postop_evaluation/refusal.hpp"

namespace trident::postop_evaluation {

std::string_view toString(RefusalReason reason) {
    switch (reason) {
        case RefusalReason::INVALID_INPUT: return "invalid_input";
        case RefusalReason::SMALL_OVERLAP: return "small_overlap";
        case RefusalReason::POOR_METRIC: return "poor_metric";
        case RefusalReason::LEVEL_JUMP: return "level_jump";
        case RefusalReason::NOT_CONVERGED: return "not_converged";
        case RefusalReason::IMPLANT_NOT_FOUND: return "implant_not_found";
        case RefusalReason::NOT_AN_IMPLANT: return "not_an_implant";
    }
    return "unknown";
}

}  // namespace trident::postop_evaluation
