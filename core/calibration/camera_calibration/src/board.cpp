#include "trident/camera_calibration/board.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace trident::camera_calibration {
namespace {

const std::map<std::string, cv::aruco::PREDEFINED_DICTIONARY_NAME>& dictionaries() {
    using namespace cv::aruco;
    static const std::map<std::string, PREDEFINED_DICTIONARY_NAME> d = {
        {"DICT_4X4_50", DICT_4X4_50},     {"DICT_4X4_100", DICT_4X4_100},   {"DICT_4X4_250", DICT_4X4_250},
        {"DICT_4X4_1000", DICT_4X4_1000}, {"DICT_5X5_50", DICT_5X5_50},     {"DICT_5X5_100", DICT_5X5_100},
        {"DICT_5X5_250", DICT_5X5_250},   {"DICT_5X5_1000", DICT_5X5_1000}, {"DICT_6X6_50", DICT_6X6_50},
        {"DICT_6X6_100", DICT_6X6_100},   {"DICT_6X6_250", DICT_6X6_250},   {"DICT_6X6_1000", DICT_6X6_1000},
        {"DICT_7X7_50", DICT_7X7_50},     {"DICT_7X7_100", DICT_7X7_100},   {"DICT_7X7_250", DICT_7X7_250},
        {"DICT_7X7_1000", DICT_7X7_1000}, {"DICT_ARUCO_ORIGINAL", DICT_ARUCO_ORIGINAL}};
    return d;
}

int dictionarySize(const std::string& name) {
    const auto pos = name.find_last_of('_');
    if (name == "DICT_ARUCO_ORIGINAL") return 1024;
    return std::stoi(name.substr(pos + 1));
}

// An OpenCV ChArUco board and the map from OpenCV's board frame to ours (see board.hpp): OpenCV may
// put y up (markers' corners counter-clockwise seen with y down); then ours is (x, H - y).
struct Charuco {
    cv::Ptr<cv::aruco::Dictionary> dict;
    cv::Ptr<cv::aruco::CharucoBoard> board;
    bool flip_y = false;
    double height = 0;
    cv::Point3f toOurs(const cv::Point3f& p) const {
        return flip_y ? cv::Point3f(p.x, static_cast<float>(height - p.y), 0.0f) : cv::Point3f(p.x, p.y, 0.0f);
    }
};

Charuco makeCharuco(const BoardSpec& spec) {
    Charuco c;
    c.dict = cv::aruco::getPredefinedDictionary(dictionaries().at(spec.dictionary));
    c.board = cv::aruco::CharucoBoard::create(spec.cols, spec.rows, static_cast<float>(spec.square_mm),
                                              static_cast<float>(spec.marker_mm), c.dict);
    c.height = spec.rows * spec.square_mm;
    const auto& m = c.board->objPoints.at(0);
    const double cross = (m[1].x - m[0].x) * (m[3].y - m[0].y) - (m[1].y - m[0].y) * (m[3].x - m[0].x);
    c.flip_y = cross < 0;
    return c;
}

cv::Mat toGrey8(const cv::Mat& image) {
    cv::Mat grey = image;
    if (grey.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    else if (grey.channels() == 4) cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
    if (grey.depth() == CV_16U) grey.convertTo(grey, CV_8U, 1.0 / 256.0);
    else if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);
    return grey;
}

double meanAround(const cv::Mat& grey, cv::Point2f p, int r) {
    const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
    double sum = 0;
    int n = 0;
    for (int v = y - r; v <= y + r; ++v)
        for (int u = x - r; u <= x + r; ++u)
            if (u >= 0 && v >= 0 && u < grey.cols && v < grey.rows) sum += grey.at<std::uint8_t>(v, u), ++n;
    return n ? sum / n : -1.0;
}

std::optional<ViewDetection> detectChessboard(const cv::Mat& grey, const BoardSpec& spec) {
    const cv::Size pattern(spec.cols, spec.rows);
    // Find on a reduced copy of large images (fast), refine on the full image.
    cv::Mat small = grey;
    double scale = 1.0;
    while (small.cols > 1280) {
        cv::pyrDown(small, small);
        scale *= 2.0;
    }
    std::vector<cv::Point2f> corners;
    const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK;
    if (!cv::findChessboardCorners(small, pattern, corners, flags)) return std::nullopt;
    if (static_cast<int>(corners.size()) != spec.cols * spec.rows) return std::nullopt;
    for (auto& p : corners) p = cv::Point2f(static_cast<float>((p.x + 0.5) * scale - 0.5), static_cast<float>((p.y + 0.5) * scale - 0.5));
    // Sub-pixel refinement with a window well inside a square.
    double min_d = 1e9;
    for (int r = 0; r < spec.rows; ++r)
        for (int c = 0; c + 1 < spec.cols; ++c)
            min_d = std::min(min_d, cv::norm(corners[r * spec.cols + c + 1] - corners[r * spec.cols + c]));
    const int win = std::clamp(static_cast<int>(min_d * 0.35), 2, 11);
    cv::cornerSubPix(grey, corners, cv::Size(win, win), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
    const auto at = [&](int c, int r) { return corners[r * spec.cols + c]; };
    // Handedness: board x then y must turn clockwise in the image (y down); else mirror each row.
    const cv::Point2f ex = at(1, 0) - at(0, 0), ey = at(0, 1) - at(0, 0);
    if (ex.x * ey.y - ex.y * ey.x < 0) {
        for (int r = 0; r < spec.rows; ++r)
            std::reverse(corners.begin() + r * spec.cols, corners.begin() + (r + 1) * spec.cols);
    }
    // 180 degree ambiguity: the square diagonally outside corner (0, 0) must be the dark one.
    if ((spec.cols + spec.rows) % 2 == 1) {
        const cv::Point2f p0 = at(0, 0), dx = at(1, 0) - p0, dy = at(0, 1) - p0;
        const int r = std::max(1, static_cast<int>(min_d * 0.15));
        const double diag = meanAround(grey, p0 - 0.5f * dx - 0.5f * dy, r);
        const double side = meanAround(grey, p0 + 0.5f * dx - 0.5f * dy, r);
        if (diag > side) std::reverse(corners.begin(), corners.end());
    }
    ViewDetection d;
    d.image_points = corners;
    d.board_points = boardCorners(spec);
    d.ids.resize(corners.size());
    for (std::size_t i = 0; i < corners.size(); ++i) d.ids[i] = static_cast<int>(i);
    return d;
}

std::optional<ViewDetection> detectCharuco(const cv::Mat& grey, const BoardSpec& spec) {
    const Charuco ch = makeCharuco(spec);
    std::vector<std::vector<cv::Point2f>> marker_corners, rejected;
    std::vector<int> marker_ids;
    auto params = cv::aruco::DetectorParameters::create();
    cv::aruco::detectMarkers(grey, ch.dict, marker_corners, marker_ids, params, rejected);
    if (marker_ids.empty()) return std::nullopt;
    cv::aruco::refineDetectedMarkers(grey, ch.board, marker_corners, marker_ids, rejected);
    std::vector<cv::Point2f> corners;
    std::vector<int> ids;
    cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, ch.board, corners, ids);
    if (ids.size() < 6) return std::nullopt;
    // Sub-pixel refinement in a window that stays inside the gap between a corner and its markers.
    double side_px = 0;
    for (const auto& m : marker_corners) side_px += 0.25 * (cv::norm(m[1] - m[0]) + cv::norm(m[2] - m[1]) +
                                                            cv::norm(m[3] - m[2]) + cv::norm(m[0] - m[3]));
    side_px /= static_cast<double>(marker_corners.size());
    const double gap_px = 0.5 * (spec.square_mm - spec.marker_mm) / spec.marker_mm * side_px;
    const int win = std::clamp(static_cast<int>(0.8 * gap_px), 2, 11);
    cv::cornerSubPix(grey, corners, cv::Size(win, win), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
    ViewDetection d;
    d.image_points = corners;
    d.ids = ids;
    for (int id : ids) d.board_points.push_back(ch.toOurs(ch.board->chessboardCorners.at(id)));
    return d;
}

}  // namespace

void validate(const BoardSpec& s, const std::string& where) {
    const bool chess = s.kind == BoardSpec::Kind::CHESSBOARD;
    const int min = chess ? 2 : 3;
    if (s.cols < min || s.rows < min || s.cols > 100 || s.rows > 100)
        throw ConfigError(where + ": cols/rows", "need " + std::to_string(min) + " to 100 " +
                                                     (chess ? "inner corners" : "squares") + " each way, got " +
                                                     std::to_string(s.cols) + " x " + std::to_string(s.rows));
    if (!(s.square_mm > 0) || !std::isfinite(s.square_mm))
        throw ConfigError(where + ": square_mm", "must be a positive number of mm");
    if (!(s.margin_mm >= 0)) throw ConfigError(where + ": margin_mm", "must be >= 0");
    if (chess) {
        if (s.cols == s.rows)
            throw ConfigError(where + ": cols/rows", "a square chessboard (cols = rows) has no defined orientation");
        if ((s.cols + s.rows) % 2 == 0)
            throw ConfigError(where + ": cols/rows",
                              "cols + rows must be odd, else the board looks the same turned by 180 degrees and "
                              "the cameras' corner orders may disagree");
        return;
    }
    if (!(s.marker_mm > 0) || !(s.marker_mm < s.square_mm))
        throw ConfigError(where + ": marker_mm", "must be positive and smaller than square_mm");
    if (!dictionaries().count(s.dictionary))
        throw ConfigError(where + ": dictionary", "unknown ArUco dictionary \"" + s.dictionary +
                                                      "\" (expected an OpenCV name such as DICT_4X4_50)");
    if (dictionarySize(s.dictionary) < s.cols * s.rows / 2)
        throw ConfigError(where + ": dictionary", s.dictionary + " has too few markers for " + std::to_string(s.cols) +
                                                      " x " + std::to_string(s.rows) + " squares");
}

BoardSpec readBoardSpec(const config::JsonReader& root) {
    root.expectObject({"kind", "cols", "rows", "square_mm", "marker_mm", "dictionary", "margin_mm"});
    BoardSpec s;
    const std::string kind = root.requiredString("kind");
    if (kind == "chessboard") s.kind = BoardSpec::Kind::CHESSBOARD;
    else if (kind == "charuco") s.kind = BoardSpec::Kind::CHARUCO;
    else root.fail("kind", "expected \"chessboard\" or \"charuco\", got \"" + kind + "\"");
    s.cols = static_cast<int>(root.optionalInteger("cols", -1, 2, 100));
    s.rows = static_cast<int>(root.optionalInteger("rows", -1, 2, 100));
    if (!root.has("cols")) root.fail("cols", "required");
    if (!root.has("rows")) root.fail("rows", "required");
    s.square_mm = root.requiredNumber("square_mm", 1e-3, 1e4);
    s.margin_mm = root.optionalNumber("margin_mm", s.square_mm, 0.0, 1e4);
    if (s.kind == BoardSpec::Kind::CHARUCO) {
        s.marker_mm = root.requiredNumber("marker_mm", 1e-3, 1e4);
        s.dictionary = root.optionalString("dictionary").value_or("DICT_4X4_50");
    } else if (root.has("marker_mm") || root.has("dictionary")) {
        root.fail(root.has("marker_mm") ? "marker_mm" : "dictionary", "only for \"charuco\" boards");
    }
    validate(s, root.source());
    return s;
}

BoardSpec loadBoardSpec(const std::filesystem::path& path) {
    const config::Json j = config::readJsonFile(path);
    return readBoardSpec(config::JsonReader(j, path.string()));
}

config::Json toJson(const BoardSpec& s) {
    config::Json j;
    j["kind"] = s.kind == BoardSpec::Kind::CHESSBOARD ? "chessboard" : "charuco";
    j["cols"] = s.cols;
    j["rows"] = s.rows;
    j["square_mm"] = s.square_mm;
    j["margin_mm"] = s.margin_mm;
    if (s.kind == BoardSpec::Kind::CHARUCO) {
        j["marker_mm"] = s.marker_mm;
        j["dictionary"] = s.dictionary;
    }
    return j;
}

void saveBoardSpec(const BoardSpec& spec, const std::filesystem::path& path) {
    validate(spec, path.string());
    std::ofstream out(path);
    if (!out) throw ConfigError(path.string(), "cannot write");
    out << toJson(spec).dump(2) << "\n";
}

std::vector<cv::Point3f> boardCorners(const BoardSpec& spec) {
    std::vector<cv::Point3f> pts;
    if (spec.kind == BoardSpec::Kind::CHESSBOARD) {
        for (int r = 0; r < spec.rows; ++r)
            for (int c = 0; c < spec.cols; ++c)
                pts.emplace_back(static_cast<float>(c * spec.square_mm), static_cast<float>(r * spec.square_mm), 0.0f);
        return pts;
    }
    const Charuco ch = makeCharuco(spec);
    for (const auto& p : ch.board->chessboardCorners) pts.push_back(ch.toOurs(p));
    return pts;
}

std::optional<ViewDetection> detectBoard(const cv::Mat& image, const BoardSpec& spec) {
    if (image.empty()) return std::nullopt;
    const cv::Mat grey = toGrey8(image);
    return spec.kind == BoardSpec::Kind::CHESSBOARD ? detectChessboard(grey, spec) : detectCharuco(grey, spec);
}

cv::Mat boardTexture(const BoardSpec& spec, double px_per_mm, cv::Point2d& origin_mm) {
    const double s = spec.square_mm;
    // Texels an integer fraction of a square, so square edges fall on texel boundaries.
    const int per_square = std::max(4, static_cast<int>(std::ceil(s * px_per_mm)));
    const double texel = s / per_square;
    const int margin_tx = static_cast<int>(std::lround(spec.margin_mm / texel));
    const bool chess = spec.kind == BoardSpec::Kind::CHESSBOARD;
    const int squares_x = chess ? spec.cols + 1 : spec.cols, squares_y = chess ? spec.rows + 1 : spec.rows;
    const double sx0 = chess ? -s : 0.0, sy0 = chess ? -s : 0.0;  // squares' top-left corner
    origin_mm = cv::Point2d(sx0 - margin_tx * texel, sy0 - margin_tx * texel);
    const int w = squares_x * per_square + 2 * margin_tx, h = squares_y * per_square + 2 * margin_tx;
    cv::Mat tex(h, w, CV_8U, cv::Scalar(255));
    if (chess) {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const int i = (x - margin_tx) >= 0 ? (x - margin_tx) / per_square : -1;
                const int j = (y - margin_tx) >= 0 ? (y - margin_tx) / per_square : -1;
                if (x < margin_tx || y < margin_tx || i >= squares_x || j >= squares_y) continue;
                if ((i + j) % 2 == 0) tex.at<std::uint8_t>(y, x) = 0;  // square (i - 1, j - 1) in board.hpp terms
            }
        return tex;
    }
    const Charuco ch = makeCharuco(spec);
    const int n = ch.dict->markerSize + 2;  // cells including the one-cell black border
    struct Marker {
        cv::Point2d c0, ex, ey;  // our frame: corner 0, and the sides to corners 1 and 3
        cv::Mat cells;
    };
    std::vector<Marker> markers;
    std::map<std::pair<int, int>, std::size_t> by_square;
    for (std::size_t k = 0; k < ch.board->objPoints.size(); ++k) {
        const auto& q = ch.board->objPoints[k];
        Marker m;
        const cv::Point3f p0 = ch.toOurs(q[0]), p1 = ch.toOurs(q[1]), p3 = ch.toOurs(q[3]);
        m.c0 = cv::Point2d(p0.x, p0.y);
        m.ex = cv::Point2d(p1.x - p0.x, p1.y - p0.y);
        m.ey = cv::Point2d(p3.x - p0.x, p3.y - p0.y);
        cv::aruco::drawMarker(ch.dict, ch.board->ids[k], n, m.cells, 1);
        const cv::Point2d centre = m.c0 + 0.5 * m.ex + 0.5 * m.ey;
        by_square[{static_cast<int>(std::floor(centre.x / s)), static_cast<int>(std::floor(centre.y / s))}] = markers.size();
        markers.push_back(m);
    }
    for (int y = margin_tx; y < margin_tx + squares_y * per_square; ++y)
        for (int x = margin_tx; x < margin_tx + squares_x * per_square; ++x) {
            const int i = (x - margin_tx) / per_square, j = (y - margin_tx) / per_square;
            const auto it = by_square.find({i, j});
            if (it == by_square.end()) {
                tex.at<std::uint8_t>(y, x) = 0;  // black square
                continue;
            }
            const Marker& m = markers[it->second];
            const cv::Point2d p(origin_mm.x + (x + 0.5) * texel, origin_mm.y + (y + 0.5) * texel);
            const cv::Point2d d = p - m.c0;
            const double a = d.dot(m.ex) / m.ex.dot(m.ex), b = d.dot(m.ey) / m.ey.dot(m.ey);
            if (a < 0 || b < 0 || a >= 1 || b >= 1) continue;  // white square around the marker
            tex.at<std::uint8_t>(y, x) = m.cells.at<std::uint8_t>(static_cast<int>(b * n), static_cast<int>(a * n));
        }
    return tex;
}

}  // namespace trident::camera_calibration
