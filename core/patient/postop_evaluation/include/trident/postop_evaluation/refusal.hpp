#pragma once
// How the post-operative evaluation refuses: an EvaluationRefused (a trident::ConfigError, so the
// shell exits with 2) whose what() is a complete sentence and whose reason() lets a caller react.
#include <string>
#include <string_view>

#include "trident/sdk/errors.hpp"

namespace trident::postop_evaluation {

enum class RefusalReason {
    INVALID_INPUT,      // an empty volume, a bad option value, a degenerate plan
    SMALL_OVERLAP,      // the two fields of view overlap too little (before or after registering)
    POOR_METRIC,        // the final mutual-information metric is worse than the limit
    LEVEL_JUMP,         // the last (full-resolution) level moved the transform more than the limit
    NOT_CONVERGED,      // the last level ran out of iterations
    IMPLANT_NOT_FOUND,  // nothing implant-like within the search radius of the plan
    NOT_AN_IMPLANT,     // found something, but its length or diameter is not the implant's
};

std::string_view toString(RefusalReason reason);  // "small_overlap", ...

class EvaluationRefused : public ConfigError {
public:
    EvaluationRefused(RefusalReason reason, const std::string& message, std::string where = "")
        : ConfigError(std::move(where), message), reason_(reason) {}
    RefusalReason reason() const noexcept { return reason_; }

private:
    RefusalReason reason_;
};

}  // namespace trident::postop_evaluation
