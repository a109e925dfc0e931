// example_registration: paired points in the given order, least squares (Eigen::umeyama, no scale).
// A template for third-party registration plugins: parameters read with trident::PluginParams, every
// refusal returned as accepted = false with a reason and a sentence, never a fit it would not trust.
// Parameters: {"min_points": 4, "max_rms_mm": 1.0}.
#include <Eigen/Geometry>
#include <cmath>
#include <trident/sdk/sdk.hpp>

namespace {

class ExampleRegistration final : public trident::RegistrationMethod {
public:
    void configure(const trident::PluginConfig& config) override {
        const trident::PluginParams params(config);
        params.root().expectObject({"min_points", "max_rms_mm"});
        min_points_ = static_cast<int>(params.root().optionalInteger("min_points", 4, 3, 1000));
        max_rms_mm_ = params.root().optionalNumber("max_rms_mm", 1.0, 0.01, 10.0);
    }

    trident::RegistrationResult registerPoints(const trident::RegistrationInput& input) override {
        trident::RegistrationResult out;
        out.method = "example";
        const auto n = static_cast<int>(input.fixed.size());
        if (n != static_cast<int>(input.moving.size()) || n < min_points_) {
            return refuse(out, "too_few_points", "example_registration needs at least " + std::to_string(min_points_) +
                                                     " pairs in the same order, got " + std::to_string(n) + " and " +
                                                     std::to_string(input.moving.size()));
        }
        Eigen::Matrix3Xd fixed(3, n), moving(3, n);
        for (int i = 0; i < n; ++i) {
            fixed.col(i) = input.fixed[static_cast<std::size_t>(i)].p;
            moving.col(i) = input.moving[static_cast<std::size_t>(i)].p;
        }
        if (!fixed.allFinite() || !moving.allFinite()) return refuse(out, "non_finite_input", "a point is not finite");
        const Eigen::Isometry3d t(Eigen::umeyama(moving, fixed, false));
        double sum = 0.0;
        for (int i = 0; i < n; ++i) {
            const double e = (t * moving.col(i) - fixed.col(i)).norm();
            out.fre_mm.push_back(e);
            out.correspondence.push_back(i);
            sum += e * e;
        }
        out.fre_rms_mm = std::sqrt(sum / n);
        out.points_used = n;
        out.moving_to_fixed = trident::RigidTransform(input.moving[0].frame, input.fixed[0].frame, t);
        if (out.fre_rms_mm > max_rms_mm_) {
            return refuse(out, "poor_fit", "example_registration: RMS " + std::to_string(out.fre_rms_mm) +
                                               " mm is beyond max_rms_mm " + std::to_string(max_rms_mm_));
        }
        out.report_json = trident::Json{{"fre_rms_mm", out.fre_rms_mm}, {"points", n},
                                        {"parameters", {{"min_points", min_points_}, {"max_rms_mm", max_rms_mm_}}}}
                              .dump();
        return out;
    }

private:
    static trident::RegistrationResult refuse(trident::RegistrationResult r, std::string reason, std::string message) {
        r.accepted = false;
        r.refusal = std::move(reason);
        r.message = std::move(message);
        return r;
    }

    int min_points_ = 4;
    double max_rms_mm_ = 1.0;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"example_registration", "1.0.0", "Example: ordered paired-point least squares (Umeyama)"};
    d.factories.registration = trident::makeFactory<trident::RegistrationMethod, ExampleRegistration>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
