// trace_registration: core/patient/surface_registration's marker-free registration as a RegistrationMethod.
// The enamel surface is extracted from RegistrationInput::volume (ITK segmentation, VTK surface; kept
// for the next registration on the same volume), the trace (reference frame) matched to it by trimmed
// point-to-plane ICP from the coarse start of the landmarks (fixed[k] picked in the image, moving[k]
// touched, in that order). Parameters: {"trim_fraction", "tip_radius_mm", "min_teeth",
// "max_surface_rms_mm"}; the surface RMS limit can only tighten the site's registration.max_fre_mm.
// Every refusal is returned as accepted = false with the reason and the sentence.
#include <mutex>

#include "trident/sdk/sdk.hpp"
#include "trident/surface_registration/result_json.hpp"
#include "trident/surface_registration/trace.hpp"

namespace {

namespace sr = trident::surface_registration;

std::vector<Eigen::Vector3d> coordinates(const std::vector<trident::FramedPoint>& points, const std::string& frame,
                                         const std::string& what) {
    std::vector<Eigen::Vector3d> out;
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (points[i].frame != frame) {
            throw trident::FrameMismatchError(what + " " + std::to_string(i + 1) + " is in frame '" + points[i].frame +
                                              "', expected '" + frame + "'");
        }
        out.push_back(points[i].p);
    }
    return out;
}

trident::RegistrationResult refused(const std::string& reason, const std::string& message, const std::string& report) {
    trident::RegistrationResult out;
    out.accepted = false;
    out.method = "trace";
    out.refusal = reason;
    out.message = message;
    out.report_json = report;
    return out;
}

class TraceRegistration final : public trident::RegistrationMethod {
public:
    void configure(const trident::PluginConfig& config) override {
        const trident::PluginParams params(config);
        const auto& root = params.root();
        root.expectObject({"trim_fraction", "tip_radius_mm", "min_teeth", "max_surface_rms_mm"});
        options_ = {};
        options_.trim_fraction = root.optionalNumber("trim_fraction", options_.trim_fraction, 0.5, 1.0);
        options_.tip_radius_mm = root.optionalNumber("tip_radius_mm", options_.tip_radius_mm, 0.0, 5.0);
        options_.min_teeth = static_cast<int>(root.optionalInteger("min_teeth", options_.min_teeth, 1, 32));
        options_.max_surface_rms_mm = root.optionalNumber("max_surface_rms_mm", options_.max_surface_rms_mm, 0.01, 5.0);
    }

    std::string inputKind() const override { return "trace"; }

    trident::RegistrationResult registerPoints(const trident::RegistrationInput& input) override {
        if (!input.volume) {
            return refused("INVALID_INPUT", "trace registration needs the CBCT the trace is matched to (no volume given)",
                           "{}");
        }
        if (input.trace.empty()) {
            return refused("TOO_FEW_POINTS", "trace registration needs a trace of the teeth (no trace points given)", "{}");
        }
        const auto trace = coordinates(input.trace, trident::frames::kReference, "trace point");
        sr::TraceLandmarks landmarks;
        landmarks.image_mm = coordinates(input.fixed, trident::frames::kImage, "image landmark");
        landmarks.tracker_mm = coordinates(input.moving, trident::frames::kReference, "touched landmark");
        const auto targets = coordinates(input.targets, trident::frames::kImage, "target");
        auto options = options_;
        options.max_surface_rms_mm = std::min(options.max_surface_rms_mm, input.limits.max_fre_mm);
        try {
            const auto& surface = surfaceOf(*input.volume);
            const auto r = sr::registerTrace(surface, trace, landmarks, targets, options);
            trident::RegistrationResult out;
            out.method = "trace";
            out.moving_to_fixed = r.reference_to_image;
            out.fre_rms_mm = r.surface_rms_mm;
            out.surface_rms_mm = r.surface_rms_mm;
            out.points_used = r.points_used;
            out.points_rejected = r.points_rejected;
            for (const auto& t : r.targets) out.predicted_tre_mm.push_back(t.predicted_tre_mm);
            out.warnings = r.warnings;
            out.report_json = sr::toJson(r, options).dump();
            return out;
        } catch (const sr::TraceRefused& e) {
            auto out = refused(std::string(sr::toString(e.reason())), e.what(), sr::toJson(e, options).dump());
            out.points_used = e.fit().points_used;
            out.points_rejected = e.fit().points_rejected;
            return out;
        }
    }

private:
    // The surface of `volume`, extracted once per volume (a registration is redone on the same scan).
    const sr::EnamelSurface& surfaceOf(const trident::Volume& volume) {
        std::lock_guard lock(mutex_);
        std::uint64_t hash = 1469598103934665603ull;  // FNV-1a over the voxels: the same scan, not the same address
        for (const std::int16_t v : volume.voxels) hash = (hash ^ static_cast<std::uint16_t>(v)) * 1099511628211ull;
        const auto key = volume.series_uid + "|" + std::to_string(volume.voxels.size()) + "|" + std::to_string(hash);
        if (!surface_ || key != surface_key_) {
            surface_ = sr::extractEnamelSurface(volume);
            surface_key_ = key;
        }
        return *surface_;
    }

    sr::TraceOptions options_;
    std::mutex mutex_;
    std::optional<sr::EnamelSurface> surface_;
    std::string surface_key_;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"trace_registration", "0.1.0",
                  "Marker-free registration: teeth traced with the pointer matched to the CBCT's enamel surface "
                  "(ITK, VTK; trimmed point-to-plane ICP, conditioning checked, predicted error)"};
    d.factories.registration = trident::makeFactory<trident::RegistrationMethod, TraceRegistration>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
