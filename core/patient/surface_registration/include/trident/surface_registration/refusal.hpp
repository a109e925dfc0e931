#pragma once
// How trace registration refuses: a TraceRefused (a trident::ConfigError, so the shell exits with 2)
// whose what() is a complete sentence, whose reason() lets a caller react, and which carries the
// figures of the refused fit (never its transform).
#include <string>
#include <string_view>

#include "trident/sdk/errors.hpp"

namespace trident::surface_registration {

enum class TraceRefusalReason {
    INVALID_INPUT,        // an option out of range, an empty surface
    NON_FINITE_INPUT,     // a NaN or infinite coordinate
    DUPLICATE_POINTS,     // too many repeated trace points (a frozen stream), or two landmarks at one place
    TOO_FEW_POINTS,       // fewer than min_points trace points
    TOO_FEW_LANDMARKS,    // fewer than 3 landmark pairs, or image and tracker lists of different sizes
    COLLINEAR_LANDMARKS,  // the landmarks (nearly) on one line, in either frame
    NOT_CONVERGED,        // the ICP did not settle within max_iterations
    TOO_MANY_REJECTED,    // more points rejected than max_rejected_fraction
    POOR_FIT,             // surface RMS above max_surface_rms_mm
    LANDMARK_MISMATCH,    // the fit puts a landmark farther than max_landmark_error_mm from its image point
    TOO_FEW_TEETH,        // the used points lie on fewer than min_teeth teeth
    DEGENERATE,           // a direction of motion the trace does not constrain (one flat surface)
};

std::string_view toString(TraceRefusalReason reason);  // "poor_fit", ...

}  // namespace trident::surface_registration
