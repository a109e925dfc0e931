#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <set>
#include <sstream>

#include "bundle_adjustment.hpp"
#include "format.hpp"
#include "rotation.hpp"
#include "trident/camera_calibration/calibration.hpp"

namespace trident::camera_calibration {
namespace {

using detail::fmt;
using detail::fromAngleAxis;
using detail::kNaN;
using detail::median;
using detail::toAngleAxis;

// Known names first (left, middle, right), then the rest in name order.
std::vector<std::string> cameraOrder(const std::set<std::string>& names) {
    std::vector<std::string> out;
    for (const char* n : {"left", "middle", "right"})
        if (names.count(n)) out.emplace_back(n);
    for (const auto& n : names)
        if (n != "left" && n != "middle" && n != "right") out.push_back(n);
    return out;
}

Eigen::Matrix3d rodrigues(const cv::Mat& rvec) {
    cv::Mat R;
    cv::Rodrigues(rvec, R);
    Eigen::Matrix3d out;
    cv::cv2eigen(R, out);
    return out;
}

Eigen::Vector3d vec3(const cv::Mat& m) {
    cv::Mat d;
    m.convertTo(d, CV_64F);
    return Eigen::Vector3d(d.at<double>(0), d.at<double>(1), d.at<double>(2));
}

// Nearest rotation to the sum of rotations (chordal L2 mean).
Eigen::Matrix3d meanRotation(const std::vector<Eigen::Matrix3d>& Rs) {
    Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
    for (const auto& R : Rs) sum += R;
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
    if (R.determinant() < 0) {
        Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
        D(2, 2) = -1;
        R = svd.matrixU() * D * svd.matrixV().transpose();
    }
    return R;
}

struct CameraState {
    std::string name;
    cv::Size size;
    std::vector<const ViewDetection*> kept;
    cv::Mat K, dist;
    std::map<int, std::pair<cv::Mat, cv::Mat>> board_pose;  // view -> (rvec, tvec) board -> camera
    double rms = 0;
};

// Zhang's method for one camera, dropping outlier views (named in `dropped`) until none is left.
void calibrateOne(CameraState& cam, const CalibrationOptions& opt, std::vector<std::string>& dropped) {
    const int flags = opt.fix_k3 ? cv::CALIB_FIX_K3 : 0;
    for (int round = 0; round < 4; ++round) {
        if (static_cast<int>(cam.kept.size()) < opt.min_views)
            throw CalibrationRefused("camera " + cam.name + ": " + std::to_string(cam.kept.size()) +
                                     " usable board views, at least " + std::to_string(opt.min_views) +
                                     " are needed" + (dropped.empty() ? "" : " (after dropping outlier views)"));
        std::vector<std::vector<cv::Point3f>> obj;
        std::vector<std::vector<cv::Point2f>> img;
        for (const auto* d : cam.kept) obj.push_back(d->board_points), img.push_back(d->image_points);
        std::vector<cv::Mat> rvecs, tvecs;
        cam.K = cv::Mat();
        cam.dist = cv::Mat();
        cam.rms = cv::calibrateCamera(obj, img, cam.size, cam.K, cam.dist, rvecs, tvecs, flags,
                                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
        std::vector<double> view_rms(cam.kept.size());
        for (std::size_t i = 0; i < cam.kept.size(); ++i) {
            std::vector<cv::Point2f> proj;
            cv::projectPoints(obj[i], rvecs[i], tvecs[i], cam.K, cam.dist, proj);
            double ss = 0;
            for (std::size_t k = 0; k < proj.size(); ++k) {
                const cv::Point2f e = proj[k] - img[i][k];
                ss += e.dot(e);
            }
            view_rms[i] = std::sqrt(ss / static_cast<double>(proj.size()));
        }
        const double limit = std::max(opt.outlier_min_px, opt.outlier_factor * median(view_rms));
        std::vector<const ViewDetection*> keep;
        for (std::size_t i = 0; i < cam.kept.size(); ++i) {
            if (view_rms[i] > limit) {
                dropped.push_back("view " + std::to_string(cam.kept[i]->view) + " in " + cam.name + ": RMS " +
                                  fmt(view_rms[i]) + " px > limit " + fmt(limit) + " px");
            } else {
                keep.push_back(cam.kept[i]);
            }
        }
        if (keep.size() == cam.kept.size()) {
            cam.board_pose.clear();
            for (std::size_t i = 0; i < cam.kept.size(); ++i) cam.board_pose[cam.kept[i]->view] = {rvecs[i], tvecs[i]};
            return;
        }
        cam.kept = keep;
    }
    throw CalibrationRefused("camera " + cam.name + ": outlier views kept appearing after 4 rounds of rejection");
}

}  // namespace

double reprojectionRms(const camera::CameraModel& cam, const ViewDetection& det, const cv::Mat& rvec,
                       const cv::Mat& tvec) {
    const Eigen::Matrix3d R = rodrigues(rvec);
    const Eigen::Vector3d t = vec3(tvec);
    // The camera's own extrinsics are ignored here: (rvec, tvec) is board -> camera.
    const camera::CameraModel local("c", cam.intrinsics(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    double ss = 0;
    for (std::size_t k = 0; k < det.board_points.size(); ++k) {
        const auto& b = det.board_points[k];
        const Eigen::Vector3d Xc = R * Eigen::Vector3d(b.x, b.y, b.z) + t;
        const Eigen::Vector2d px = local.project(Xc);
        ss += (px - Eigen::Vector2d(det.image_points[k].x, det.image_points[k].y)).squaredNorm();
    }
    return det.board_points.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(det.board_points.size()));
}

RigCalibration calibrateRigFromDetections(const std::vector<ViewDetection>& detections,
                                          const std::map<std::string, cv::Size>& image_sizes,
                                          const CalibrationOptions& opt, const Progress& progress) {
    RigCalibration out;
    CalibrationReport& rep = out.report;
    // Group the usable detections by camera.
    std::set<std::string> names;
    int n_views = 0;
    for (const auto& d : detections) {
        if (d.image_points.size() != d.board_points.size())
            throw Error("calibrateRigFromDetections: view " + std::to_string(d.view) + " in " + d.camera +
                        " has different numbers of image and board points");
        if (d.view < 0) throw Error("calibrateRigFromDetections: negative view index");
        if (!image_sizes.count(d.camera))
            throw Error("calibrateRigFromDetections: no image size for camera " + d.camera);
        names.insert(d.camera);
        n_views = std::max(n_views, d.view + 1);
    }
    if (!names.count(opt.world_camera))
        throw CalibrationRefused("the world camera \"" + opt.world_camera + "\" saw the board in no view");
    const auto order = cameraOrder(names);
    std::vector<CameraState> cams;
    for (const auto& n : order) {
        CameraState c;
        c.name = n;
        c.size = image_sizes.at(n);
        for (const auto& d : detections) {
            if (d.camera != n) continue;
            if (static_cast<int>(d.image_points.size()) < opt.min_points) {
                rep.dropped_views.push_back("view " + std::to_string(d.view) + " in " + n + ": " +
                                            std::to_string(d.image_points.size()) + " corners, fewer than " +
                                            std::to_string(opt.min_points));
                continue;
            }
            c.kept.push_back(&d);
        }
        cams.push_back(std::move(c));
    }

    // 1. Zhang's method per camera.
    int step = 0;
    const int steps = static_cast<int>(cams.size()) + 1;
    for (auto& c : cams) {
        if (progress) progress("calibrate " + c.name, step, steps);
        calibrateOne(c, opt, rep.dropped_views);
        rep.zhang_rms_px[c.name] = c.rms;
        ++step;
    }

    // 2. Each camera relative to the world camera from the views both saw (eqs. 4-6).
    const std::size_t w = static_cast<std::size_t>(
        std::find_if(cams.begin(), cams.end(), [&](const CameraState& c) { return c.name == opt.world_camera; }) -
        cams.begin());
    std::vector<detail::BaCamera> ba_cams(cams.size());
    for (std::size_t c = 0; c < cams.size(); ++c) {
        auto& b = ba_cams[c];
        const cv::Mat& K = cams[c].K;
        b.intrinsics[0] = K.at<double>(0, 0), b.intrinsics[1] = K.at<double>(1, 1);
        b.intrinsics[2] = K.at<double>(0, 2), b.intrinsics[3] = K.at<double>(1, 2);
        for (int k = 0; k < 5; ++k) b.intrinsics[4 + k] = cams[c].dist.at<double>(k);
        b.world = c == w;
        if (b.world) continue;
        std::vector<Eigen::Matrix3d> Rs;
        std::vector<Eigen::Vector3d> ts;
        for (const auto& [view, pose] : cams[c].board_pose) {
            const auto it = cams[w].board_pose.find(view);
            if (it == cams[w].board_pose.end()) continue;
            const auto rel = camera::relativeToMiddle(rodrigues(pose.first), vec3(pose.second),
                                                      rodrigues(it->second.first), vec3(it->second.second));
            Rs.push_back(rel.R);
            ts.push_back(rel.t);
        }
        if (static_cast<int>(Rs.size()) < opt.min_shared_views)
            throw CalibrationRefused("camera " + cams[c].name + " shares " + std::to_string(Rs.size()) +
                                     " usable board views with " + opt.world_camera + ", at least " +
                                     std::to_string(opt.min_shared_views) + " are needed");
        const Eigen::Matrix3d R = meanRotation(Rs);
        Eigen::Vector3d t = Eigen::Vector3d::Zero();
        for (const auto& x : ts) t += x / static_cast<double>(ts.size());
        const Eigen::Vector3d aa = toAngleAxis(R);
        for (int k = 0; k < 3; ++k) b.pose[k] = aa[k], b.pose[3 + k] = t[k];
    }

    // 3. Board poses in the world frame: from the world camera, else from any camera that saw it.
    std::vector<std::array<double, 6>> views(static_cast<std::size_t>(n_views), std::array<double, 6>{});
    std::vector<bool> seen(static_cast<std::size_t>(n_views), false);
    for (std::size_t pass = 0; pass < 2; ++pass) {
        for (std::size_t c = 0; c < cams.size(); ++c) {
            if ((pass == 0) != (c == w)) continue;
            const Eigen::Matrix3d Rcw = fromAngleAxis(ba_cams[c].pose);
            const Eigen::Vector3d tcw(ba_cams[c].pose[3], ba_cams[c].pose[4], ba_cams[c].pose[5]);
            for (const auto& [view, pose] : cams[c].board_pose) {
                if (seen[view]) continue;
                const Eigen::Matrix3d R = Rcw.transpose() * rodrigues(pose.first);
                const Eigen::Vector3d t = Rcw.transpose() * (vec3(pose.second) - tcw);
                const Eigen::Vector3d aa = toAngleAxis(R);
                for (int k = 0; k < 3; ++k) views[view][k] = aa[k], views[view][3 + k] = t[k];
                seen[view] = true;
            }
        }
    }

    // 4. Joint bundle adjustment of everything.
    std::vector<detail::BaObservation> obs;
    for (std::size_t c = 0; c < cams.size(); ++c) {
        for (const auto* d : cams[c].kept) {
            for (std::size_t k = 0; k < d->image_points.size(); ++k) {
                const auto& b = d->board_points[k];
                obs.push_back({static_cast<int>(c), d->view, d->image_points[k].x, d->image_points[k].y, b.x, b.y, b.z});
            }
        }
    }
    if (progress) progress("bundle adjustment", step, steps);
    const auto ba = detail::bundleAdjust(ba_cams, views, obs, opt.huber_px, opt.fix_k3, opt.max_iterations);
    if (!ba.usable) throw Error("bundle adjustment failed: " + ba.summary);
    rep.ba_iterations = ba.iterations;
    if (progress) progress("bundle adjustment", steps, steps);

    // 5. The rig and the report.
    for (std::size_t c = 0; c < cams.size(); ++c) {
        const auto& b = ba_cams[c];
        camera::Intrinsics in;
        in.K << b.intrinsics[0], 0, b.intrinsics[2], 0, b.intrinsics[1], b.intrinsics[3], 0, 0, 1;
        for (int k = 0; k < 5; ++k) in.dist[k] = b.intrinsics[4 + k];
        in.width = cams[c].size.width;
        in.height = cams[c].size.height;
        const Eigen::Vector3d t(b.pose[3], b.pose[4], b.pose[5]);
        out.rig.cameras.emplace_back(cams[c].name, in, b.world ? Eigen::Matrix3d::Identity() : fromAngleAxis(b.pose),
                                     b.world ? Eigen::Vector3d::Zero() : t);
    }
    std::map<std::pair<int, int>, std::pair<double, int>> per_view;  // (camera, view) -> (sum sq, n)
    std::vector<std::pair<double, int>> per_cam(cams.size(), {0.0, 0});
    std::vector<std::vector<int>> grid(cams.size(), std::vector<int>(static_cast<std::size_t>(opt.grid_cols * opt.grid_rows), 0));
    double total = 0;
    rep.depth_min_seen_mm = std::numeric_limits<double>::infinity();
    rep.depth_max_seen_mm = -std::numeric_limits<double>::infinity();
    std::set<int> used_views;
    for (const auto& o : obs) {
        double u, v;
        detail::project(ba_cams[o.camera], views[o.view], o, u, v);
        const double e2 = (u - o.u) * (u - o.u) + (v - o.v) * (v - o.v);
        auto& pv = per_view[{o.camera, o.view}];
        pv.first += e2, pv.second += 1;
        per_cam[o.camera].first += e2, per_cam[o.camera].second += 1;
        total += e2;
        used_views.insert(o.view);
        const auto& size = cams[o.camera].size;
        const int gx = std::clamp(static_cast<int>(o.u / size.width * opt.grid_cols), 0, opt.grid_cols - 1);
        const int gy = std::clamp(static_cast<int>(o.v / size.height * opt.grid_rows), 0, opt.grid_rows - 1);
        grid[o.camera][static_cast<std::size_t>(gy * opt.grid_cols + gx)] = 1;
        const Eigen::Vector3d Xw = fromAngleAxis(views[o.view].data()) * Eigen::Vector3d(o.X, o.Y, o.Z) +
                                   Eigen::Vector3d(views[o.view][3], views[o.view][4], views[o.view][5]);
        rep.depth_min_seen_mm = std::min(rep.depth_min_seen_mm, Xw.z());
        rep.depth_max_seen_mm = std::max(rep.depth_max_seen_mm, Xw.z());
    }
    rep.ba_rms_px = obs.empty() ? 0.0 : std::sqrt(total / static_cast<double>(obs.size()));
    rep.views_used = static_cast<int>(used_views.size());
    for (std::size_t c = 0; c < cams.size(); ++c) {
        const auto& name = cams[c].name;
        rep.camera_rms_px[name] = per_cam[c].second ? std::sqrt(per_cam[c].first / per_cam[c].second) : kNaN;
        auto& vr = rep.view_rms_px[name];
        vr.assign(static_cast<std::size_t>(n_views), kNaN);
        for (const auto& [key, val] : per_view)
            if (key.first == static_cast<int>(c)) vr[static_cast<std::size_t>(key.second)] = std::sqrt(val.first / val.second);
        int cells = 0;
        for (int g : grid[c]) cells += g;
        const double coverage = static_cast<double>(cells) / (opt.grid_cols * opt.grid_rows);
        rep.image_coverage[name] = coverage;
        if (coverage < opt.min_image_coverage)
            rep.warnings.push_back("camera " + name + ": the board covered " + fmt(100 * coverage, 0) +
                                   "% of the image (grid " + std::to_string(opt.grid_cols) + " x " +
                                   std::to_string(opt.grid_rows) + "), less than " +
                                   fmt(100 * opt.min_image_coverage, 0) +
                                   "%: the lens distortion is extrapolated near the image border");
    }
    const double span = opt.depth_max_mm - opt.depth_min_mm;
    const double covered =
        std::max(0.0, std::min(rep.depth_max_seen_mm, opt.depth_max_mm) - std::max(rep.depth_min_seen_mm, opt.depth_min_mm));
    if (span > 0 && covered / span < opt.min_depth_coverage)
        rep.warnings.push_back("the board poses spanned depths " + fmt(rep.depth_min_seen_mm, 0) + "-" +
                               fmt(rep.depth_max_seen_mm, 0) + " mm, " + fmt(100 * covered / span, 0) +
                               "% of the working depth " + fmt(opt.depth_min_mm, 0) + "-" + fmt(opt.depth_max_mm, 0) +
                               " mm (less than " + fmt(100 * opt.min_depth_coverage, 0) + "%)");
    return out;
}

RigCalibration calibrateRig(const std::vector<std::map<std::string, cv::Mat>>& views, const BoardSpec& spec,
                            const Progress& progress, const CalibrationOptions& options) {
    validate(spec, "board");
    std::vector<ViewDetection> dets;
    std::map<std::string, cv::Size> sizes;
    std::vector<std::string> not_found;
    for (std::size_t v = 0; v < views.size(); ++v) {
        if (progress) progress("detect", static_cast<int>(v), static_cast<int>(views.size()));
        for (const auto& [camera, image] : views[v]) {
            if (image.empty()) continue;
            const auto it = sizes.find(camera);
            if (it == sizes.end()) sizes[camera] = image.size();
            else if (it->second != image.size())
                throw ConfigError("view " + std::to_string(v) + " in " + camera,
                                  "image size differs from the camera's other images");
            auto d = detectBoard(image, spec);
            if (!d) {
                not_found.push_back("view " + std::to_string(v) + " in " + camera);
                continue;
            }
            d->camera = camera;
            d->view = static_cast<int>(v);
            dets.push_back(std::move(*d));
        }
    }
    if (progress) progress("detect", static_cast<int>(views.size()), static_cast<int>(views.size()));
    auto cal = calibrateRigFromDetections(dets, sizes, options, progress);
    for (const auto& n : not_found) cal.report.dropped_views.push_back(n + ": board not found");
    return cal;
}

config::Json toJson(const CalibrationReport& r) {
    config::Json j;
    const auto num = [](double v) { return std::isfinite(v) ? config::Json(v) : config::Json(nullptr); };
    for (const auto& [k, v] : r.camera_rms_px) j["camera_rms_px"][k] = num(v);
    for (const auto& [k, v] : r.zhang_rms_px) j["zhang_rms_px"][k] = num(v);
    for (const auto& [k, v] : r.view_rms_px) {
        config::Json a = config::Json::array();
        for (double x : v) a.push_back(num(x));
        j["view_rms_px"][k] = a;
    }
    for (const auto& [k, v] : r.image_coverage) j["image_coverage"][k] = v;
    j["depth_range_mm"] = {num(r.depth_min_seen_mm), num(r.depth_max_seen_mm)};
    j["dropped_views"] = r.dropped_views;
    j["warnings"] = r.warnings;
    j["ba_rms_px"] = r.ba_rms_px;
    j["ba_iterations"] = r.ba_iterations;
    j["views_used"] = r.views_used;
    return j;
}

}  // namespace trident::camera_calibration
