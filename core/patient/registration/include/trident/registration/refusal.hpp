#pragma once
// How registration refuses: a RegistrationRefused (a trident::ConfigError, so the shell exits with
// 2) whose what() is a complete sentence and whose reason() lets a caller react.
#include <Eigen/Core>
#include <string>
#include <string_view>

#include "trident/sdk/errors.hpp"

namespace trident::registration {

enum class RefusalReason {
    TOO_FEW_POINTS,     // fewer than 3 fiducials
    COUNT_MISMATCH,     // ordered sets of different sizes
    NON_FINITE_INPUT,   // a NaN or infinite coordinate
    COLLINEAR,          // fiducials (nearly) on one line
    NO_CORRESPONDENCE,  // no consistent pairing found (or layout beads missing)
    AMBIGUOUS,          // two different pairings fit equally well (symmetric layout)
    OUTLIER,            // an outlier whose exclusion would leave too few fiducials
    POOR_FIT,           // the fit is beyond the site's FRE limits
    WRONG_ORDER,        // --ordered, but the points fit only in another order
    INVALID_INPUT,      // anything else (bad option value, empty volume, ...)
};

std::string_view toString(RefusalReason reason);

class RegistrationRefused : public ConfigError {
public:
    RegistrationRefused(RefusalReason reason, const std::string& message, std::string where = "")
        : ConfigError(std::move(where), message), reason_(reason) {}
    RefusalReason reason() const noexcept { return reason_; }

private:
    RefusalReason reason_;
};

// A number as the messages print it (up to 4 significant digits after rounding to 0.001).
std::string formatNumber(double v);
// "(x, y, z)" with formatNumber.
std::string formatPoint(double x, double y, double z);
inline std::string formatPoint(const Eigen::Vector3d& p) { return formatPoint(p.x(), p.y(), p.z()); }

}  // namespace trident::registration
