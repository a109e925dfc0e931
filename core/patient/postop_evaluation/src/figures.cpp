// Fused pre/post-op pictures of the evaluation (see figures.hpp), drawn with OpenCV.
#include "trident/postop_evaluation/figures.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "volume_ops.hpp"

namespace trident::postop_evaluation {
namespace {

// A picture plane in the pre-op frame: pixel (c, r) is centre + (c - w/2) px u - (r - h/2) px v.
struct Plane {
    Eigen::Vector3d centre, u, v;
    int size = 0;
    double px = 0.1;
    Eigen::Vector3d at(int c, int r) const { return centre + ((c - 0.5 * size) * u - (r - 0.5 * size) * v) * px; }
    cv::Point2d pixel(const Eigen::Vector3d& p) const {
        const Eigen::Vector3d d = p - centre;
        return {d.dot(u) / px + 0.5 * size, -d.dot(v) / px + 0.5 * size};
    }
};

unsigned char grey(double hu, const FigureOptions& o) {
    return static_cast<unsigned char>(std::clamp((hu - o.window_low_hu) / (o.window_high_hu - o.window_low_hu), 0.0, 1.0) * 255.0);
}

// Pre-op grey in every channel, the registered post-op in red; or a checkerboard of the two.
cv::Mat render(const Volume& preop, const Volume& postop, const RigidTransform& postop_to_preop, const Plane& p,
               const FigureOptions& o, bool checker) {
    const RigidTransform to_postop = postop_to_preop.inverse();
    cv::Mat img(p.size, p.size, CV_8UC3);
    const double cell = o.checker_mm / p.px;
    for (int r = 0; r < p.size; ++r)
        for (int c = 0; c < p.size; ++c) {
            const Eigen::Vector3d x = p.at(c, r);
            const unsigned char pre = grey(detail::sample(preop, x), o);
            const unsigned char post = grey(detail::sample(postop, to_postop.applyToPoint(x)), o);
            cv::Vec3b& px = img.at<cv::Vec3b>(r, c);
            if (checker) {
                const bool odd = (static_cast<int>(c / cell) + static_cast<int>(r / cell)) % 2 != 0;
                px = odd ? cv::Vec3b(post, post, post) : cv::Vec3b(pre, pre, pre);
            } else {
                px = cv::Vec3b(pre, pre, std::max(pre, post));
            }
        }
    return img;
}

// The outline of a cylinder (entry, apex, radius) cut by the plane: its two sides and ends when the
// plane contains the axis, a circle-like polygon of its cross-section otherwise.
void drawImplant(cv::Mat& img, const Plane& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                 const cv::Scalar& colour) {
    const Eigen::Vector3d axis = (b - a).normalized();
    const Eigen::Vector3d n = p.u.cross(p.v);
    const int thick = std::max(1, p.size / 350);
    if (std::abs(axis.dot(n)) < 0.5) {  // along: the projected rectangle
        const Eigen::Vector3d side = (n.cross(axis)).normalized() * radius;
        std::vector<cv::Point> poly;
        const std::vector<Eigen::Vector3d> corners{a + side, b + side, b - side, a - side};
        for (const Eigen::Vector3d& q : corners) poly.emplace_back(p.pixel(q));
        cv::polylines(img, poly, true, colour, thick, cv::LINE_AA);
        cv::line(img, p.pixel(a), p.pixel(b), colour, 1, cv::LINE_AA);
    } else {  // across: the ellipse where the plane cuts the cylinder
        const double t = (p.centre - a).dot(n) / axis.dot(n);
        const Eigen::Vector3d c = a + t * axis;
        const Eigen::Vector3d e1 = (axis.cross(n)).normalized();
        const Eigen::Vector3d e2 = axis.cross(e1);
        std::vector<cv::Point> poly;
        for (int k = 0; k < 64; ++k) {
            const double phi = 2.0 * std::numbers::pi * k / 64;
            const Eigen::Vector3d q = c + radius * (std::cos(phi) * e1 + std::sin(phi) * e2);
            poly.emplace_back(p.pixel(q - (q - p.centre).dot(n) / axis.dot(n) * axis));  // onto the plane along the axis
        }
        cv::polylines(img, poly, true, colour, thick, cv::LINE_AA);
        cv::drawMarker(img, p.pixel(c), colour, cv::MARKER_CROSS, 10, 1);
    }
}

void legend(cv::Mat& img, const std::string& title) {
    const double scale = img.cols / 700.0;
    const auto text = [&](const std::string& s, int row, const cv::Scalar& colour) {
        cv::putText(img, s, cv::Point(8, static_cast<int>((18 + 20 * row) * scale)), cv::FONT_HERSHEY_SIMPLEX, 0.5 * scale,
                    colour, std::max(1, static_cast<int>(scale)), cv::LINE_AA);
    };
    text(title, 0, cv::Scalar(255, 255, 255));
    text("planned", 1, cv::Scalar(0, 220, 0));
    text("actual", 2, cv::Scalar(0, 230, 255));
}

}  // namespace

std::vector<std::string> writeFigures(const Volume& preop, const Volume& postop, const ImplantPlan& plan,
                                      const Evaluation& e, const std::filesystem::path& dir, const FigureOptions& o) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw ConfigError(dir.string(), "cannot create the figures folder: " + ec.message());
    const Eigen::Vector3d axis = (e.planned_apex_mm - e.planned_entry_mm).normalized();
    const Eigen::Vector3d mid = 0.5 * (e.planned_entry_mm + e.planned_apex_mm);
    // In-plane "up" is against the axis (entry at the top); the first plane's other direction is the
    // most left-right one (mesiodistal-ish for a posterior site), the second is orthogonal.
    const Eigen::Vector3d up = -axis;
    Eigen::Vector3d side = (Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(axis) * axis);
    if (side.norm() < 1e-3) side = Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitY().dot(axis) * axis;
    side.normalize();
    const Eigen::Vector3d side2 = axis.cross(side).normalized();
    const int size = static_cast<int>(std::lround(2.0 * o.half_width_mm / o.pixel_mm));
    const Plane along1{mid, side, up, size, o.pixel_mm}, along2{mid, side2, up, size, o.pixel_mm};
    const Plane across{mid, side, side2, size, o.pixel_mm};
    const double radius = 0.5 * (plan.implant.diameter_mm > 0.0 ? plan.implant.diameter_mm : 4.0);

    struct Item {
        std::string name, title;
        const Plane* plane;
        bool checker;
    };
    const std::vector<Item> items{{"along_axis_1.png", "along the planned axis (1)", &along1, false},
                                  {"along_axis_2.png", "along the planned axis (2)", &along2, false},
                                  {"across_axis.png", "across the planned axis, mid-depth", &across, false},
                                  {"checkerboard.png", "pre-op / registered post-op", &along1, true}};
    std::vector<std::string> names;
    for (const auto& it : items) {
        cv::Mat img = render(preop, postop, e.registration.postop_to_preop, *it.plane, o, it.checker);
        drawImplant(img, *it.plane, e.planned_entry_mm, e.planned_apex_mm, radius, cv::Scalar(0, 220, 0));
        drawImplant(img, *it.plane, e.actual_entry_mm, e.actual_apex_mm, radius, cv::Scalar(0, 230, 255));
        legend(img, it.title);
        const std::filesystem::path file = dir / it.name;
        if (!cv::imwrite(file.string(), img)) throw ConfigError(file.string(), "cannot write the figure");
        names.push_back(it.name);
    }
    return names;
}

}  // namespace trident::postop_evaluation
