// fiducial_registration: core/patient/registration's paired-point registration as a RegistrationMethod.
// Parameters: {"fle_mm": 0.25, "outlier_factor": 3, "min_line_spread_mm": 1, "min_fiducials": 3,
//              "max_fre_mm": -, "max_fiducial_error_mm": -}; the limits, when given, tighten the site's
// (RegistrationInput::limits), never loosen them. The order is free unless RegistrationInput::ordered.
// Every refusal is returned as accepted = false with the reason, the sentence and what to re-touch.
#include "trident/registration/paired.hpp"
#include "trident/registration/result_json.hpp"
#include "trident/sdk/sdk.hpp"

namespace {

namespace reg = trident::registration;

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

// The SDK's form of a paired fit (accepted or refused).
trident::RegistrationResult toResult(const reg::PairedResult& r) {
    trident::RegistrationResult out;
    out.method = "fiducial";
    out.moving_to_fixed = r.moving_to_fixed;
    out.fre_mm = r.fre_mm;  // NaN where a fiducial was not used
    out.fre_rms_mm = r.fre_rms_mm;
    out.correspondence = r.correspondence;
    for (const auto& x : r.outliers) out.excluded.push_back({x.fixed_index, x.moving_index, x.error_mm, x.reason});
    for (int m : r.missing) out.excluded.push_back({m, -1, 0.0, "no tracker point matches fiducial " + std::to_string(m + 1)});
    out.extra_moving = r.extra_moving;
    out.points_used = static_cast<int>(r.used.size());
    out.points_rejected = static_cast<int>(r.outliers.size());
    out.predicted_tre_mm = r.predicted_tre_mm;
    out.warnings = r.warnings;
    return out;
}

trident::RegistrationResult refused(const std::string& reason, const std::string& message) {
    trident::RegistrationResult out;
    out.accepted = false;
    out.method = "fiducial";
    out.refusal = reason;
    out.message = message;
    out.report_json = nlohmann::json{{"accepted", false}, {"reason", reason}, {"message", message}}.dump();
    return out;
}

class FiducialRegistration final : public trident::RegistrationMethod {
public:
    void configure(const trident::PluginConfig& config) override {
        const trident::PluginParams params(config);
        const auto& root = params.root();
        options_ = {};  // a key left out takes its default, not the previous configuration's value
        root.expectObject({"fle_mm", "outlier_factor", "min_line_spread_mm", "min_fiducials", "max_fre_mm",
                           "max_fiducial_error_mm"});
        options_.fle_mm = root.optionalNumber("fle_mm", options_.fle_mm, 1e-6, 100.0);
        options_.outlier_factor = root.optionalNumber("outlier_factor", options_.outlier_factor, 1e-3, 1e6);
        options_.min_line_spread_mm = root.optionalNumber("min_line_spread_mm", options_.min_line_spread_mm, 0.0, 1e3);
        options_.min_fiducials = static_cast<int>(root.optionalInteger("min_fiducials", options_.min_fiducials, 3, 1000));
        max_fre_mm_ = root.maybeNumber("max_fre_mm", 1e-3, 100.0);
        max_fiducial_error_mm_ = root.maybeNumber("max_fiducial_error_mm", 1e-3, 100.0);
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
        auto options = options_;
        options.ordered = input.ordered;
        options.max_fre_mm = std::min(input.limits.max_fre_mm, max_fre_mm_.value_or(input.limits.max_fre_mm));
        options.max_fiducial_error_mm = std::min(input.limits.max_fiducial_error_mm,
                                                 max_fiducial_error_mm_.value_or(input.limits.max_fiducial_error_mm));
        const auto targets = coordinates(input.targets);
        try {
            const auto r = reg::registerPoints(coordinates(input.fixed), coordinates(input.moving), targets, options,
                                               fixed_frame, moving_frame);
            auto out = toResult(r);
            out.report_json = reg::toJson(r, targets, options).dump();
            return out;
        } catch (const reg::FitRefused& e) {
            auto out = toResult(e.fit());
            out.accepted = false;
            out.refusal = std::string(reg::toString(e.reason()));
            out.message = e.what();
            out.retouch = e.retouch();
            out.report_json = reg::toJson(e, options).dump();
            return out;
        } catch (const reg::RegistrationRefused& e) {
            return refused(std::string(reg::toString(e.reason())), e.what());
        }
    }

private:
    reg::PairedOptions options_;
    std::optional<double> max_fre_mm_, max_fiducial_error_mm_;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"fiducial_registration", "0.2.0",
                  "Paired-point fiducial registration (Umeyama): order-free pairing, outlier exclusion, FRE limits, Fitzpatrick TRE"};
    d.factories.registration = trident::makeFactory<trident::RegistrationMethod, FiducialRegistration>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
