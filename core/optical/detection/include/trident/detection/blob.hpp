#pragma once
// A detected bright blob (candidate LED marker) and the rules that accept or reject it.
#include <Eigen/Core>

#include "trident/detection/params.hpp"

namespace trident::detection {

// Pixel rectangle, inclusive origin, like cv::Rect.
struct BBox {
    int x = 0, y = 0, width = 0, height = 0;
};

// Coordinates: pixel (col, row) has its centre at (x, y) = (col, row), the OpenCV convention;
// the top-left pixel covers [-0.5, 0.5] x [-0.5, 0.5].
struct Blob {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // grey centroid with weights I - background
    double area = 0.0;           // bright pixels (8-connected)
    double peak = 0.0;           // DN
    double sum_intensity = 0.0;  // sum of weights I - background, DN
    double background = 0.0;     // the B subtracted in the weights, DN
    double major = 0.0, minor = 0.0;  // full axes (px) of the ellipse with the pixel set's second
                                      // moments (unweighted, each pixel a unit square): a disc's diameter
    int saturated_pixels = 0;    // pixels >= saturation level
    BBox bbox;
};

enum class RejectReason { None, TooSmall, TooLarge, Border, Elongated, SaturatedPlateau };
const char* toString(RejectReason reason);

// Full ellipse axes (major, minor) from the central second moments of a pixel set (px^2), adding the
// 1/12 variance of a unit pixel so that a single pixel has axes ~1.15 px, not 0.
Eigen::Vector2d ellipseAxes(double var_x, double var_y, double cov_xy);

// The rules in their order: area (too small, too large), then border. Needs only area and bbox.
RejectReason precheckBlob(double area, const BBox& bbox, const DetectionParams& params, int image_width,
                          int image_height);
// precheckBlob, then elongation (major / minor), then saturated plateau.
RejectReason classifyBlob(const Blob& blob, const DetectionParams& params, int image_width, int image_height);

}  // namespace trident::detection
