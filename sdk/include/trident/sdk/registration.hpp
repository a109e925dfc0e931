#pragma once
// Registration methods: tracker measurements of the patient (fiducials touched, teeth traced) -> the
// rigid transform reference -> image, with its quality, or a refusal that says why.
//
// A method never returns a transform it would not trust: `accepted == false` carries the reason, a
// complete sentence and what to re-touch; the shell also checks every accepted result against the
// site's limits (RegistrationLimits) whatever the method.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "trident/sdk/config.hpp"
#include "trident/sdk/frames.hpp"
#include "trident/sdk/volume.hpp"

namespace trident {

// Site policy (site keys registration.max_fre_mm, .max_fiducial_error_mm, .max_verification_error_mm).
struct RegistrationLimits {
    double max_fre_mm = 1.0;             // RMS residual of the points used (fiducials: FRE; traces: surface RMS)
    double max_fiducial_error_mm = 1.5;  // residual of any one fiducial used
    double max_verification_error_mm = 1.0;  // a landmark not used, touched after registering
};

struct RegistrationInput {
    std::vector<FramedPoint> fixed;    // fiducials or landmarks in the image frame
    std::vector<FramedPoint> moving;   // the same touched with the tracker (reference frame); any order unless `ordered`
    std::vector<FramedPoint> targets;  // points (fixed frame) where the error is predicted (the implant site)
    bool ordered = false;              // moving[i] is the partner of fixed[i]
    // Surface methods: points traced on the teeth (reference frame) and the image they are matched to.
    std::vector<FramedPoint> trace;
    const Volume* volume = nullptr;
    RegistrationLimits limits;
};

// A fixed point left out of the fit.
struct ExcludedPoint {
    int fixed_index = -1;
    int moving_index = -1;  // -1: no tracker point (missing)
    double error_mm = 0.0;  // distance under the final fit
    std::string reason;     // a complete sentence
};

struct RegistrationResult {
    bool accepted = true;
    std::string refusal;             // when refused: a reason code, lower case, e.g. "poor_fit", "degenerate"
    std::string message;             // when refused: a complete sentence
    std::vector<int> retouch;        // fixed indices the user is offered to touch again
    std::string method;              // "fiducial", "trace", ... (what the method registered from)
    RigidTransform moving_to_fixed;  // the fit (when refused: the fit that was refused, if any)
    std::vector<double> fre_mm;      // per fixed point; NaN where not used
    double fre_rms_mm = 0.0;         // over the points used
    std::vector<int> correspondence; // moving index per fixed point, -1 where not used
    std::vector<ExcludedPoint> excluded;
    std::vector<int> extra_moving;   // tracker points that matched no fixed point
    std::optional<double> surface_rms_mm;  // surface methods
    int points_used = 0;
    int points_rejected = 0;
    std::vector<double> predicted_tre_mm;  // per target
    std::vector<std::string> warnings;
    // The method's own full report as JSON text ("{}" when it has none); front ends show and keep it.
    std::string report_json = "{}";
};

class RegistrationMethod {
public:
    virtual ~RegistrationMethod() = default;
    virtual void configure(const PluginConfig& config) = 0;
    // What the method needs: "points" (fixed and moving), "trace" (a trace, the volume and >= 3 landmarks).
    virtual std::string inputKind() const { return "points"; }
    virtual RegistrationResult registerPoints(const RegistrationInput& input) = 0;
};

}  // namespace trident
