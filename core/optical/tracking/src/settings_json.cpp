#include "trident/tracking/settings_json.hpp"

namespace trident::tracking {

PipelineSettings readPipelineSettings(const config::JsonReader& node, const std::vector<std::string>& extra_allowed) {
    std::vector<std::string> allowed = {"mode", "detection", "matching", "desync_tolerance_ms",
                                        "identification_tolerance_mm"};
    allowed.insert(allowed.end(), extra_allowed.begin(), extra_allowed.end());
    node.expectObject(allowed);
    PipelineSettings s;
    if (auto mode = node.optionalString("mode")) {
        if (*mode != "full" && *mode != "roi") node.fail("mode", "expected \"full\" or \"roi\", got \"" + *mode + "\"");
        s.roi_mode = *mode == "roi";
    }
    if (auto d = node.optionalChild("detection")) {
        d->expectObject({"threshold_dn", "auto_k", "min_area_px", "max_area_px", "max_elongation", "max_blobs"});
        if (auto t = d->maybeNumber("threshold_dn", 0.0, 65535.0)) {
            s.detection.threshold_mode = detection::ThresholdMode::Absolute;
            s.detection.threshold = *t;
        }
        s.detection.auto_k = d->optionalNumber("auto_k", s.detection.auto_k, 1.0, 100.0);
        s.detection.min_area = static_cast<int>(d->optionalInteger("min_area_px", s.detection.min_area, 1, 100000));
        s.detection.max_area = static_cast<int>(d->optionalInteger("max_area_px", s.detection.max_area, 1, 1000000));
        if (s.detection.max_area < s.detection.min_area) d->fail("max_area_px", "must not be below min_area_px");
        s.detection.max_elongation = d->optionalNumber("max_elongation", s.detection.max_elongation, 1.0, 100.0);
        s.detection.max_blobs = static_cast<int>(d->optionalInteger("max_blobs", s.detection.max_blobs, 1, 100000));
    }
    if (auto m = node.optionalChild("matching")) {
        m->expectObject({"epipolar_tolerance_px", "transfer_tolerance_px", "sigma_px"});
        s.matching.epipolar_tolerance_px =
            m->optionalNumber("epipolar_tolerance_px", s.matching.epipolar_tolerance_px, 0.01, 100.0);
        s.matching.transfer_tolerance_px =
            m->optionalNumber("transfer_tolerance_px", s.matching.transfer_tolerance_px, 0.01, 100.0);
        s.matching.sigma_px = m->optionalNumber("sigma_px", s.matching.sigma_px, 1e-4, 10.0);
    }
    s.desync_tolerance_ms = node.optionalNumber("desync_tolerance_ms", s.desync_tolerance_ms, 0.0, 1000.0);
    s.identification_tolerance_mm =
        node.optionalNumber("identification_tolerance_mm", s.identification_tolerance_mm, 0.01, 10.0);
    return s;
}

}  // namespace trident::tracking
