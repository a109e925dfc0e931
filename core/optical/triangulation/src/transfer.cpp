#include "trident/triangulation/transfer.hpp"

namespace trident::triangulation {

std::optional<TransferredPoint> transferToThirdView(const std::vector<camera::CameraModel>& cameras,
                                                    const Observation& a, const Observation& b, std::size_t third,
                                                    const TriangulationOptions& options) {
    if (third >= cameras.size() || third == a.camera || third == b.camera) return std::nullopt;
    const TriangulatedPoint p = triangulate(cameras, {a, b}, options);
    if (!p.ok()) return std::nullopt;
    const camera::CameraModel& cam = cameras[third];
    if (!cam.isInFront(p.point, options.min_depth_mm)) return std::nullopt;
    TransferredPoint t;
    t.point = p.point;
    t.pixel = cam.project(p.point);
    t.pair_rms_px = p.rms_px;
    t.in_image = cam.isInImage(t.pixel);
    return t;
}

}  // namespace trident::triangulation
