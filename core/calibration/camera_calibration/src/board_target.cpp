#include "trident/camera_calibration/board_target.hpp"

#include <algorithm>
#include <cmath>

namespace trident::camera_calibration {

image_simulation::PlanarTarget planarTarget(const BoardSpec& spec) {
    validate(spec, "board");
    if (spec.kind == BoardSpec::Kind::CHESSBOARD)
        return image_simulation::chessboardTarget(spec.cols, spec.rows, spec.square_mm, spec.margin_mm);
    cv::Point2d origin;
    const cv::Mat tex = boardTexture(spec, 10.0, origin);  // 0.1 mm texels
    image_simulation::PlanarTarget t;
    t.pattern = image_simulation::PlanarTarget::Pattern::TEXTURE;
    const double texel = spec.square_mm / std::max(4, static_cast<int>(std::ceil(spec.square_mm * 10.0)));
    t.x_min_mm = origin.x;
    t.y_min_mm = origin.y;
    t.x_max_mm = origin.x + tex.cols * texel;
    t.y_max_mm = origin.y + tex.rows * texel;
    t.texture_width = tex.cols;
    t.texture_height = tex.rows;
    t.texture.assign(tex.data, tex.data + tex.total());
    return t;
}

}  // namespace trident::camera_calibration
