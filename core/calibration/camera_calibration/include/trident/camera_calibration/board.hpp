#pragma once
// Calibration boards (chessboard, ChArUco) and their detection with OpenCV (paper section 2.1.1:
// Zhang's method needs the board's corners in each image).
//
// Board frame (both kinds): the board plane is z = 0, x along the columns, y along the rows, mm,
// seen from the front with +z pointing away from the camera. Chessboard: inner corner (c, r) is at
// (c s, r s) and the square diagonally outside corner (0, 0) is black; detection orders the corners
// so (detections of a board whose cols + rows is odd are unambiguous; an even sum leaves a 180 degree
// ambiguity, which loadBoardSpec refuses). ChArUco: squares cols x rows, corner ids as OpenCV's,
// the first row of squares at y in [0, s].
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "trident/config/json_reader.hpp"

namespace trident::camera_calibration {

struct BoardSpec {
    enum class Kind { CHESSBOARD, CHARUCO };
    Kind kind = Kind::CHESSBOARD;
    int cols = 9, rows = 6;  // inner corners (chessboard) or squares (ChArUco)
    double square_mm = 20.0;
    double marker_mm = 0.0;  // ChArUco marker side
    std::string dictionary = "DICT_4X4_50";
    double margin_mm = 20.0;  // white plate margin around the squares (for rendering; detection needs one)
};

// {"kind": "chessboard"|"charuco", "cols", "rows", "square_mm", "marker_mm" (charuco),
//  "dictionary" (charuco, an OpenCV predefined name such as "DICT_4X4_50"), "margin_mm" (optional)}.
// Errors are trident::ConfigError naming the file and field.
BoardSpec readBoardSpec(const config::JsonReader& root);
BoardSpec loadBoardSpec(const std::filesystem::path& path);
config::Json toJson(const BoardSpec& spec);
void saveBoardSpec(const BoardSpec& spec, const std::filesystem::path& path);
// Throws ConfigError(where, ...) if the spec is unusable (sizes, marker >= square, dictionary too small...).
void validate(const BoardSpec& spec, const std::string& where);

// Every corner of the board in the board frame, indexed by corner id (chessboard: r * cols + c).
std::vector<cv::Point3f> boardCorners(const BoardSpec& spec);

struct ViewDetection {
    std::string camera;
    int view = 0;
    std::vector<cv::Point2f> image_points;  // distorted pixels (OpenCV convention), sub-pixel
    std::vector<cv::Point3f> board_points;  // board frame, mm
    std::vector<int> ids;                   // corner ids (boardCorners index)
};

// Finds the board in an 8-bit (or 16-bit, scaled) greyscale image; nullopt if not found (chessboard:
// all inner corners; ChArUco: at least 6 corners). `camera` and `view` are left for the caller.
std::optional<ViewDetection> detectBoard(const cv::Mat& image, const BoardSpec& spec);

// An 8-bit albedo raster of the board's face (0 black, 255 white), `px_per_mm` texels per mm, covering
// the plate [-margin - (chessboard: s), ...]; `origin_mm` receives the board-frame position of the
// raster's top-left corner. Used to render ChArUco boards in the simulator.
cv::Mat boardTexture(const BoardSpec& spec, double px_per_mm, cv::Point2d& origin_mm);

}  // namespace trident::camera_calibration
