#pragma once
// Registration methods: paired points -> rigid transform with its quality.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "trident/sdk/config.hpp"
#include "trident/sdk/frames.hpp"

namespace trident {

struct RegistrationInput {
    std::vector<FramedPoint> fixed;   // e.g. fiducials in the image frame
    std::vector<FramedPoint> moving;  // the same fiducials measured by the tracker (reference frame)
    std::vector<FramedPoint> targets; // points (fixed frame) where TRE is predicted
};

struct RegistrationResult {
    RigidTransform moving_to_fixed;
    std::vector<double> fre_mm;           // per fiducial
    double fre_rms_mm = 0.0;
    std::vector<double> predicted_tre_mm; // per target
    std::vector<std::string> warnings;
};

class RegistrationMethod {
public:
    virtual ~RegistrationMethod() = default;
    virtual void configure(const PluginConfig& config) = 0;
    virtual RegistrationResult registerPoints(const RegistrationInput& input) = 0;
};

}  // namespace trident
