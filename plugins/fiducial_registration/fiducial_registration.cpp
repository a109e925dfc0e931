// fiducial_registration: core/registration's paired-point registration as a RegistrationMethod.
// Parameters: {"fle_mm": 0.25, "outlier_factor": 3, "ordered": false, "min_line_spread_mm": 1,
//              "min_fiducials": 3, "max_fre_mm": 1, "max_fiducial_error_mm": 1.5}.
// A fit beyond the limits throws registration::FitRefused (a ConfigError); none is returned.
#include "trident/config/json_reader.hpp"
#include "trident/registration/paired.hpp"
#include "trident/sdk/sdk.hpp"

namespace {

// The one frame every point of a set shares (empty set: `fallback`).
std::string commonFrame(const std::vector<trident::FramedPoint>& points, const std::string& what,
                        const std::string& fallback) {
    if (points.empty()) return fallback;
    for (std::size_t i = 1; i < points.size(); ++i) {
        if (points[i].frame != points[0].frame) {
            throw trident::FrameMismatchError(what + " point " + std::to_string(i + 1) + " is in frame '" + points[i].frame +
                                              "', point 1 in '" + points[0].frame + "'; all must share one frame");
        }
    }
    return points[0].frame;
}

std::vector<Eigen::Vector3d> coordinates(const std::vector<trident::FramedPoint>& points) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& p : points) out.push_back(p.p);
    return out;
}

class FiducialRegistration final : public trident::RegistrationMethod {
public:
    void configure(const trident::PluginConfig& config) override {
        const auto json = trident::config::parseJson(config.params_json, config.where());
        const trident::config::JsonReader root(json, config.source, config.pointer);
        options_ = {};  // a key left out takes its default, not the previous configuration's value
        root.expectObject({"fle_mm", "outlier_factor", "ordered", "min_line_spread_mm", "min_fiducials", "max_fre_mm",
                           "max_fiducial_error_mm"});
        options_.fle_mm = root.optionalNumber("fle_mm", options_.fle_mm, 1e-6, 100.0);
        options_.outlier_factor = root.optionalNumber("outlier_factor", options_.outlier_factor, 1e-3, 1e6);
        options_.ordered = root.optionalBool("ordered", options_.ordered);
        options_.min_line_spread_mm = root.optionalNumber("min_line_spread_mm", options_.min_line_spread_mm, 0.0, 1e3);
        options_.min_fiducials = static_cast<int>(root.optionalInteger("min_fiducials", options_.min_fiducials, 3, 1000));
        options_.max_fre_mm = root.optionalNumber("max_fre_mm", options_.max_fre_mm, 1e-3, 100.0);
        options_.max_fiducial_error_mm =
            root.optionalNumber("max_fiducial_error_mm", options_.max_fiducial_error_mm, 1e-3, 100.0);
    }

    trident::RegistrationResult registerPoints(const trident::RegistrationInput& input) override {
        const std::string fixed_frame = commonFrame(input.fixed, "fixed", trident::frames::kImage);
        const std::string moving_frame = commonFrame(input.moving, "moving", trident::frames::kReference);
        for (std::size_t i = 0; i < input.targets.size(); ++i) {
            if (input.targets[i].frame != fixed_frame) {
                throw trident::FrameMismatchError("target " + std::to_string(i + 1) + " is in frame '" +
                                                  input.targets[i].frame + "'; targets must be in the fixed frame '" +
                                                  fixed_frame + "'");
            }
        }
        const auto r = trident::registration::registerPoints(coordinates(input.fixed), coordinates(input.moving),
                                                             coordinates(input.targets), options_, fixed_frame,
                                                             moving_frame);
        trident::RegistrationResult out;
        out.moving_to_fixed = r.moving_to_fixed;
        out.fre_mm = r.fre_mm;  // NaN where a fiducial was not used
        out.fre_rms_mm = r.fre_rms_mm;
        out.predicted_tre_mm = r.predicted_tre_mm;
        out.warnings = r.warnings;
        return out;
    }

private:
    trident::registration::PairedOptions options_;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"fiducial_registration", "0.1.0",
                  "Paired-point fiducial registration (Umeyama): order-free pairing, outlier exclusion, FRE limits, Fitzpatrick TRE"};
    d.factories.registration = trident::makeFactory<trident::RegistrationMethod, FiducialRegistration>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
