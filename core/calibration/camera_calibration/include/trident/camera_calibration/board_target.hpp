#pragma once
// A board as the image simulator's planar target (chessboard analytic, ChArUco as an albedo raster),
// in the board frame of board.hpp.
#include "trident/camera_calibration/board.hpp"
#include "trident/image_simulation/target_renderer.hpp"

namespace trident::camera_calibration {

image_simulation::PlanarTarget planarTarget(const BoardSpec& spec);

}  // namespace trident::camera_calibration
