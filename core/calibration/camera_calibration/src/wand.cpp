#include "trident/camera_calibration/wand.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <sstream>

#include "bundle_adjustment.hpp"
#include "format.hpp"
#include "rotation.hpp"
#include "trident/camera/calibration_file.hpp"
#include "trident/detection/detector.hpp"
#include "trident/frame_io/frame_folder.hpp"
#include "trident/image_simulation/image_simulator.hpp"
#include "trident/image_simulation/wand_renderer.hpp"
#include "trident/triangulation/triangulate.hpp"

namespace trident::camera_calibration {
namespace {

using detail::fmt;
using detail::fromAngleAxis;
using detail::kNaN;
using detail::median;
using detail::toAngleAxis;

// The shorter spacing over the longer one, and whether LED 0 is at the end of the shorter spacing.
std::pair<double, bool> spacingRatio(const WandSpec& s) {
    const double a = s.leds_mm[1] - s.leds_mm[0], b = s.leds_mm[2] - s.leds_mm[1];
    return {std::min(a, b) / std::max(a, b), a < b};
}

std::vector<std::string> cameraOrder(const std::map<std::string, camera::Intrinsics>& intrinsics) {
    std::vector<std::string> out;
    for (const char* n : {"left", "middle", "right"})
        if (intrinsics.count(n)) out.emplace_back(n);
    for (const auto& [n, in] : intrinsics)
        if (n != "left" && n != "middle" && n != "right") out.push_back(n);
    return out;
}

camera::CameraModel localCamera(const camera::Intrinsics& in) {
    return {"c", in, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()};
}

}  // namespace

// ---- the wand file --------------------------------------------------------------------------

void validate(const WandSpec& s, const std::string& where) {
    if (s.leds_mm.size() != 3)
        throw ConfigError(where + ": leds_mm", "expected the positions of 3 collinear LEDs, got " +
                                                   std::to_string(s.leds_mm.size()));
    for (std::size_t i = 0; i < 3; ++i) {
        if (!std::isfinite(s.leds_mm[i])) throw ConfigError(where + ": leds_mm/" + std::to_string(i), "not a finite number");
        if (i && !(s.leds_mm[i] > s.leds_mm[i - 1] + 5.0))
            throw ConfigError(where + ": leds_mm/" + std::to_string(i),
                              "LED positions must increase along the wand by more than 5 mm");
    }
    if (s.lengthMm() < 50.0 || s.lengthMm() > 2000.0)
        throw ConfigError(where + ": leds_mm", "wand length " + fmt(s.lengthMm(), 1) + " mm, expected 50-2000 mm");
    if (spacingRatio(s).first > 0.8)
        throw ConfigError(where + ": leds_mm",
                          "the two LED spacings must differ (shorter / longer at most 0.8, got " +
                              fmt(spacingRatio(s).first, 2) + ") so that the wand's ends can be told apart");
    if (!(s.led_diameter_mm > 0.1 && s.led_diameter_mm < 50.0))
        throw ConfigError(where + ": led_diameter_mm", "expected 0.1-50 mm, got " + fmt(s.led_diameter_mm, 2));
}

WandSpec readWandSpec(const config::JsonReader& root) {
    root.expectObject({"kind", "leds_mm", "led_diameter_mm"});
    if (root.has("kind") && root.requiredString("kind") != "wand")
        root.fail("kind", "expected \"wand\", got \"" + root.requiredString("kind") + "\"");
    WandSpec s;
    if (!root.has("leds_mm")) root.fail("leds_mm", "required: the LED positions along the wand, e.g. [0, 90, 250]");
    const auto& leds = root.node().at("leds_mm");
    if (!leds.is_array() || leds.size() != 3)
        root.fail("leds_mm", "expected an array of 3 LED positions (mm), got " + config::describe(leds));
    s.leds_mm = root.requiredNumbers("leds_mm", 3);
    s.led_diameter_mm = root.optionalNumber("led_diameter_mm", s.led_diameter_mm, 0.1, 50.0);
    validate(s, root.source());
    return s;
}

WandSpec loadWandSpec(const std::filesystem::path& path) {
    const config::Json j = config::readJsonFile(path);
    return readWandSpec(config::JsonReader(j, path.string()));
}

config::Json toJson(const WandSpec& s) {
    return {{"kind", "wand"}, {"leds_mm", s.leds_mm}, {"led_diameter_mm", s.led_diameter_mm}};
}

void saveWandSpec(const WandSpec& s, const std::filesystem::path& path) {
    validate(s, path.string());
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << toJson(s).dump(2) << "\n";
    if (!out) throw ConfigError(path.string(), "cannot be written");
}

// ---- detection ------------------------------------------------------------------------------

WandSearch findWand(const std::vector<Eigen::Vector2d>& blobs, const camera::Intrinsics& intrinsics,
                    const WandSpec& spec, double tol) {
    WandSearch out;
    if (blobs.size() < 3) {
        out.reason = std::to_string(blobs.size()) + " blob" + (blobs.size() == 1 ? "" : "s") + ", the wand has 3 LEDs";
        return out;
    }
    if (blobs.size() > 12) {
        out.reason = std::to_string(blobs.size()) + " blobs, too many to search for the wand (at most 12)";
        return out;
    }
    const auto cam = localCamera(intrinsics);
    std::vector<Eigen::Vector2d> ideal;
    for (const auto& b : blobs) ideal.push_back(cam.undistortPixel(b));
    const auto [ratio0, zero_at_short] = spacingRatio(spec);
    const double max_ratio = std::sqrt(ratio0);  // halfway (geometrically) between the wand's ratio and 1
    int candidates = 0, collinear = 0;
    for (std::size_t i = 0; i < blobs.size(); ++i) {
        for (std::size_t j = i + 1; j < blobs.size(); ++j) {
            for (std::size_t k = j + 1; k < blobs.size(); ++k) {
                // The ends are the farthest pair; the third blob must lie between them, on their line.
                std::array<std::size_t, 3> t{i, j, k};
                std::size_t a = i, b = j, m = k;
                double best = -1;
                for (int r = 0; r < 3; ++r) {
                    const std::size_t p = t[static_cast<std::size_t>(r)], q = t[static_cast<std::size_t>((r + 1) % 3)];
                    const double d = (ideal[p] - ideal[q]).norm();
                    if (d > best) best = d, a = p, b = q, m = t[static_cast<std::size_t>((r + 2) % 3)];
                }
                const Eigen::Vector2d ab = ideal[b] - ideal[a];
                const double len = ab.norm();
                if (len < 1e-9) continue;
                const Eigen::Vector2d am = ideal[m] - ideal[a];
                const double along = am.dot(ab) / (len * len);
                const double off = std::abs(ab.x() * am.y() - ab.y() * am.x()) / len;
                if (off > tol + 0.01 * len || along < 0.02 || along > 0.98) continue;
                ++collinear;
                const double da = (ideal[m] - ideal[a]).norm(), db = (ideal[b] - ideal[m]).norm();
                if (std::min(da, db) / std::max(da, db) > max_ratio) continue;
                // LED 0 is the end of the shorter spacing when the wand's first spacing is the shorter.
                const bool a_near = da < db;
                const std::size_t led0 = (a_near == zero_at_short) ? a : b, led2 = led0 == a ? b : a;
                WandDetection d;
                d.pixels = {blobs[led0], blobs[m], blobs[led2]};
                out.detection = d;
                ++candidates;
            }
        }
    }
    if (candidates == 1) return out;
    out.detection.reset();
    if (candidates > 1) out.reason = std::to_string(candidates) + " collinear blob triples look like the wand";
    else if (collinear > 0) out.reason = "the wand is too foreshortened to tell its ends apart";
    else out.reason = std::to_string(blobs.size()) + " blobs, no 3 of them collinear";
    return out;
}

WandSearch detectWand(const Image& image, const camera::Intrinsics& intrinsics, const WandSpec& spec,
                      const detection::DetectionParams& params, double tol) {
    const auto r = detection::detect(image, params);
    if (r.status != detection::DetectionStatus::OK && r.status != detection::DetectionStatus::NO_BLOBS) {
        WandSearch out;
        out.reason = std::string("LED detection: ") + detection::toString(r.status) + " (" + r.message + ")";
        return out;
    }
    std::vector<Eigen::Vector2d> centres;
    for (const auto& b : r.blobs) centres.push_back(b.centre);
    return findWand(centres, intrinsics, spec, tol);
}

// ---- calibration ----------------------------------------------------------------------------

WandCalibration calibrateRigWandFromDetections(const std::vector<WandDetection>& detections, int n_frames,
                                               const WandSpec& spec,
                                               const std::map<std::string, camera::Intrinsics>& intrinsics,
                                               const WandCalibrationOptions& opt, const Progress& progress,
                                               const std::vector<std::string>& rejected) {
    validate(spec, "wand");
    WandCalibration out;
    auto& rep = out.report;
    rep.rejected = rejected;
    rep.frames_total = n_frames;
    rep.wand_length_mm = spec.lengthMm();
    rep.intrinsics_refined = opt.refine_intrinsics;
    const auto order = cameraOrder(intrinsics);
    const auto w_it = std::find(order.begin(), order.end(), opt.world_camera);
    if (w_it == order.end()) throw Error("calibrateRigWand: no intrinsics for the world camera " + opt.world_camera);
    const std::size_t w = static_cast<std::size_t>(w_it - order.begin());
    const std::size_t nc = order.size(), nf = static_cast<std::size_t>(std::max(0, n_frames));

    // det[c][f]: the wand in camera c, frame f.
    std::vector<std::vector<const WandDetection*>> det(nc, std::vector<const WandDetection*>(nf, nullptr));
    for (const auto& d : detections) {
        const auto it = std::find(order.begin(), order.end(), d.camera);
        if (it == order.end()) throw Error("calibrateRigWand: no intrinsics for camera " + d.camera);
        if (d.frame < 0 || d.frame >= n_frames) throw Error("calibrateRigWand: frame index out of range");
        det[static_cast<std::size_t>(it - order.begin())][static_cast<std::size_t>(d.frame)] = &d;
    }
    std::vector<bool> active(nf, false);
    for (std::size_t f = 0; f < nf; ++f) {
        int others = 0;
        for (std::size_t c = 0; c < nc; ++c) others += c != w && det[c][f] ? 1 : 0;
        active[f] = det[w][f] && others > 0;
    }
    const auto shared = [&](std::size_t c) {
        int n = 0;
        for (std::size_t f = 0; f < nf; ++f) n += active[f] && det[c][f] ? 1 : 0;
        return n;
    };
    const auto checkFrames = [&](const std::string& when) {
        for (std::size_t c = 0; c < nc; ++c) {
            const int n = shared(c);
            rep.camera_frames[order[c]] = n;
            if (n < opt.min_frames)
                throw CalibrationRefused("camera " + order[c] + ": the wand was found in " + std::to_string(n) +
                                         " usable frames" + (c == w ? "" : " shared with " + opt.world_camera) + when +
                                         ", at least " + std::to_string(opt.min_frames) +
                                         " are needed (wave the wand through the whole working volume)");
        }
    };
    checkFrames("");

    // Image coverage: grid cells holding an LED.
    for (std::size_t c = 0; c < nc; ++c) {
        const auto& in = intrinsics.at(order[c]);
        std::vector<int> grid(static_cast<std::size_t>(opt.grid_cols * opt.grid_rows), 0);
        for (std::size_t f = 0; f < nf; ++f) {
            if (!active[f] || !det[c][f]) continue;
            for (const auto& p : det[c][f]->pixels) {
                const int gx = std::clamp(static_cast<int>(p.x() / in.width * opt.grid_cols), 0, opt.grid_cols - 1);
                const int gy = std::clamp(static_cast<int>(p.y() / in.height * opt.grid_rows), 0, opt.grid_rows - 1);
                grid[static_cast<std::size_t>(gy * opt.grid_cols + gx)] = 1;
            }
        }
        int cells = 0;
        for (int g : grid) cells += g;
        const double coverage = static_cast<double>(cells) / (opt.grid_cols * opt.grid_rows);
        rep.image_coverage[order[c]] = coverage;
        const std::string what = "camera " + order[c] + ": the wand LEDs covered " + fmt(100 * coverage, 0) +
                                 "% of the image (grid " + std::to_string(opt.grid_cols) + " x " +
                                 std::to_string(opt.grid_rows) + ")";
        if (coverage < opt.min_image_coverage)
            throw CalibrationRefused(what + ", less than " + fmt(100 * opt.min_image_coverage, 0) +
                                     "%: wave the wand across the whole field of view");
        if (coverage < opt.warn_coverage) rep.warnings.push_back(what + ", less than " + fmt(100 * opt.warn_coverage, 0) + "%");
    }

    // Bundle adjustment cameras: intrinsics as given; poses from the essential matrix.
    std::vector<detail::BaCamera> cams(nc);
    for (std::size_t c = 0; c < nc; ++c) {
        const auto& in = intrinsics.at(order[c]);
        auto& b = cams[c];
        b.intrinsics[0] = in.K(0, 0), b.intrinsics[1] = in.K(1, 1), b.intrinsics[2] = in.K(0, 2), b.intrinsics[3] = in.K(1, 2);
        for (int k = 0; k < 5; ++k) b.intrinsics[4 + k] = in.dist[static_cast<std::size_t>(k)];
        b.world = c == w;
    }
    const auto undistorted = [&](std::size_t c, const std::vector<cv::Point2d>& px) {
        const auto& in = intrinsics.at(order[c]);
        cv::Mat K, dist(1, 5, CV_64F);
        cv::eigen2cv(in.K, K);
        for (int k = 0; k < 5; ++k) dist.at<double>(k) = in.dist[static_cast<std::size_t>(k)];
        std::vector<cv::Point2d> n;
        cv::undistortPoints(px, n, K, dist);
        return n;
    };
    if (progress) progress("essential matrix", 0, static_cast<int>(nc) + 1);
    for (std::size_t c = 0; c < nc; ++c) {
        if (c == w) continue;
        std::vector<cv::Point2d> pw, pc;
        std::vector<std::size_t> frames_of;
        for (std::size_t f = 0; f < nf; ++f) {
            if (!active[f] || !det[c][f]) continue;
            for (std::size_t l = 0; l < 3; ++l) {
                pw.emplace_back(det[w][f]->pixels[l].x(), det[w][f]->pixels[l].y());
                pc.emplace_back(det[c][f]->pixels[l].x(), det[c][f]->pixels[l].y());
            }
            frames_of.push_back(f);
        }
        const auto nw = undistorted(w, pw), ncam = undistorted(c, pc);
        const double focal = 0.25 * (cams[w].intrinsics[0] + cams[w].intrinsics[1] + cams[c].intrinsics[0] + cams[c].intrinsics[1]);
        cv::Mat mask;
        // Paper eqs. 4-6 need a common target; here the relative pose comes from the epipolar geometry.
        const cv::Mat E = cv::findEssentialMat(nw, ncam, cv::Mat::eye(3, 3, CV_64F), cv::RANSAC, 0.9999,
                                               opt.essential_threshold_px / focal, mask);
        if (E.rows != 3 || E.cols != 3)
            throw CalibrationRefused("camera " + order[c] + ": no essential matrix with " + opt.world_camera +
                                     " from the wand detections (degenerate wand motion?)");
        cv::Mat R, t;
        const int inliers = cv::recoverPose(E, nw, ncam, cv::Mat::eye(3, 3, CV_64F), R, t, mask);
        rep.essential_inliers[order[c]] = inliers;
        if (inliers < opt.min_inlier_fraction * static_cast<double>(nw.size()))
            throw CalibrationRefused("camera " + order[c] + ": only " + std::to_string(inliers) + " of " +
                                     std::to_string(nw.size()) + " wand LED detections agree with one epipolar "
                                     "geometry with " + opt.world_camera +
                                     " (are the frames synchronised and the intrinsics right?)");
        // Scale from the wand length: triangulate with |t| = 1, compare the end-to-end distance.
        cv::Mat P0 = cv::Mat::eye(3, 4, CV_64F), P1(3, 4, CV_64F), X;
        R.copyTo(P1(cv::Rect(0, 0, 3, 3)));
        t.copyTo(P1(cv::Rect(3, 0, 1, 3)));
        cv::triangulatePoints(P0, P1, nw, ncam, X);
        std::vector<double> lengths;
        for (std::size_t i = 0; i < frames_of.size(); ++i) {
            const auto col = [&](std::size_t l) -> Eigen::Vector3d {
                const int j = static_cast<int>(3 * i + l);
                return Eigen::Vector3d(X.at<double>(0, j), X.at<double>(1, j), X.at<double>(2, j)) / X.at<double>(3, j);
            };
            const double len = (col(2) - col(0)).norm();
            if (std::isfinite(len) && len > 0) lengths.push_back(len);
        }
        const double unit_len = median(lengths);
        if (!(unit_len > 0))
            throw CalibrationRefused("camera " + order[c] + ": the wand could not be triangulated with " + opt.world_camera);
        const double scale = spec.lengthMm() / unit_len;
        Eigen::Matrix3d Re;
        cv::cv2eigen(R, Re);
        const Eigen::Vector3d aa = toAngleAxis(Re);
        for (int k = 0; k < 3; ++k) cams[c].pose[k] = aa[k], cams[c].pose[3 + k] = scale * t.at<double>(k);
        if (progress) progress("essential matrix", static_cast<int>(c + 1), static_cast<int>(nc) + 1);
    }
    if (progress) progress("essential matrix", static_cast<int>(nc) + 1, static_cast<int>(nc) + 1);

    // Rig from the BA cameras.
    const auto makeRig = [&]() {
        camera::CameraRig rig;
        for (std::size_t c = 0; c < nc; ++c) {
            const auto& b = cams[c];
            camera::Intrinsics in = intrinsics.at(order[c]);
            in.K << b.intrinsics[0], 0, b.intrinsics[2], 0, b.intrinsics[1], b.intrinsics[3], 0, 0, 1;
            for (int k = 0; k < 5; ++k) in.dist[static_cast<std::size_t>(k)] = b.intrinsics[4 + k];
            rig.cameras.emplace_back(order[c], in, b.world ? Eigen::Matrix3d::Identity() : fromAngleAxis(b.pose),
                                     b.world ? Eigen::Vector3d::Zero() : Eigen::Vector3d(b.pose[3], b.pose[4], b.pose[5]));
        }
        return rig;
    };
    // Initial wand poses: triangulated in the initial rig (every camera that saw it), then the line.
    std::vector<std::array<double, 6>> wands(nf, std::array<double, 6>{0, 0, 1000, 1, 0, 0});
    {
        const auto rig = makeRig();
        for (std::size_t f = 0; f < nf; ++f) {
            if (!active[f]) continue;
            std::array<Eigen::Vector3d, 3> P;
            bool ok = true;
            for (std::size_t l = 0; l < 3; ++l) {
                std::vector<triangulation::Observation> obs;
                for (std::size_t c = 0; c < nc; ++c)
                    if (det[c][f]) obs.push_back({c, det[c][f]->pixels[l]});
                const auto x = triangulation::triangulateLinear(rig.cameras, obs);
                ok = ok && x.has_value();
                if (x) P[l] = *x;
            }
            Eigen::Vector3d d = (P[2] - P[0]);
            if (!ok || !(d.norm() > 1e-6)) {
                active[f] = false;
                rep.rejected.push_back("frame " + std::to_string(f) + ": the wand could not be triangulated");
                continue;
            }
            d.normalize();
            Eigen::Vector3d p = Eigen::Vector3d::Zero();
            for (std::size_t l = 0; l < 3; ++l) p += (P[l] - spec.leds_mm[l] * d) / 3.0;
            for (int k = 0; k < 3; ++k) wands[f][static_cast<std::size_t>(k)] = p[k], wands[f][static_cast<std::size_t>(3 + k)] = d[k];
        }
    }

    // Bundle adjustment, dropping outlier frames (up to 4 rounds).
    const auto observations = [&]() {
        std::vector<detail::WandBaObservation> obs;
        for (std::size_t c = 0; c < nc; ++c)
            for (std::size_t f = 0; f < nf; ++f)
                if (active[f] && det[c][f])
                    for (int l = 0; l < 3; ++l)
                        obs.push_back({static_cast<int>(c), static_cast<int>(f), l, det[c][f]->pixels[static_cast<std::size_t>(l)].x(),
                                       det[c][f]->pixels[static_cast<std::size_t>(l)].y()});
        return obs;
    };
    const auto frameRms = [&](std::size_t c, std::size_t f) {
        double ss = 0;
        for (std::size_t l = 0; l < 3; ++l) {
            double u, v;
            detail::projectWand(cams[c], wands[f], spec.leds_mm[l], u, v);
            ss += (Eigen::Vector2d(u, v) - det[c][f]->pixels[l]).squaredNorm();
        }
        return std::sqrt(ss / 3.0);
    };
    const int rounds = 4;
    for (int round = 0; round < rounds; ++round) {
        if (progress) progress("bundle adjustment", round, rounds);
        const auto ba = detail::bundleAdjustWand(cams, wands, spec.leds_mm, observations(), opt.huber_px,
                                                 opt.refine_intrinsics, opt.max_iterations);
        if (!ba.usable) throw Error("wand bundle adjustment failed: " + ba.summary);
        rep.ba_iterations += ba.iterations;
        std::vector<double> all;
        for (std::size_t c = 0; c < nc; ++c)
            for (std::size_t f = 0; f < nf; ++f)
                if (active[f] && det[c][f]) all.push_back(frameRms(c, f));
        const double limit = std::max(opt.outlier_min_px, opt.outlier_factor * median(all));
        int dropped = 0;
        for (std::size_t f = 0; f < nf; ++f) {
            if (!active[f]) continue;
            for (std::size_t c = 0; c < nc; ++c) {
                if (!det[c][f]) continue;
                const double e = frameRms(c, f);
                if (e > limit) {
                    rep.rejected.push_back("frame " + std::to_string(f) + " in " + order[c] + ": RMS " + fmt(e) +
                                           " px > limit " + fmt(limit) + " px");
                    active[f] = false;
                    ++dropped;
                    break;
                }
            }
        }
        if (dropped == 0) break;
        if (round == rounds - 1)
            throw CalibrationRefused("outlier wand frames kept appearing after " + std::to_string(rounds) +
                                     " rounds of rejection");
        checkFrames(" after dropping outlier frames");
    }
    if (progress) progress("bundle adjustment", rounds, rounds);

    // The rig and the report.
    out.rig = makeRig();
    double total = 0;
    int total_n = 0;
    rep.depth_min_seen_mm = std::numeric_limits<double>::infinity();
    rep.depth_max_seen_mm = -std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < nc; ++c) {
        double ss = 0;
        int n = 0;
        for (std::size_t f = 0; f < nf; ++f) {
            if (!active[f] || !det[c][f]) continue;
            const double e = frameRms(c, f);
            ss += 3 * e * e;
            n += 3;
        }
        rep.camera_rms_px[order[c]] = n ? std::sqrt(ss / n) : kNaN;
        total += ss;
        total_n += n;
    }
    rep.ba_rms_px = total_n ? std::sqrt(total / total_n) : 0.0;
    std::vector<double> errors;
    for (std::size_t f = 0; f < nf; ++f) {
        if (!active[f]) continue;
        ++rep.frames_used;
        for (double s : spec.leds_mm) {
            const double z = wands[f][2] + s * wands[f][5];
            rep.depth_min_seen_mm = std::min(rep.depth_min_seen_mm, z);
            rep.depth_max_seen_mm = std::max(rep.depth_max_seen_mm, z);
        }
        // The end LEDs triangulated freely with the calibrated rig (no wand constraint).
        std::array<Eigen::Vector3d, 2> ends;
        bool ok = true;
        for (std::size_t e = 0; e < 2; ++e) {
            std::vector<triangulation::Observation> obs;
            for (std::size_t c = 0; c < nc; ++c)
                if (det[c][f]) obs.push_back({c, det[c][f]->pixels[e == 0 ? 0 : 2]});
            const auto x = triangulation::triangulate(out.rig, obs);
            ok = ok && x.ok();
            ends[e] = x.point;
        }
        if (ok) errors.push_back((ends[1] - ends[0]).norm() - spec.lengthMm());
    }
    if (!errors.empty()) {
        double sum = 0, sum_sq = 0;
        for (double e : errors) {
            sum += e;
            sum_sq += e * e;
            rep.length_error_worst_mm = std::max(rep.length_error_worst_mm, std::abs(e));
        }
        const double n = static_cast<double>(errors.size());
        rep.length_error_mean_mm = sum / n;
        rep.length_error_std_mm = errors.size() > 1 ? std::sqrt(std::max(0.0, (sum_sq - sum * sum / n) / (n - 1))) : 0.0;
    }
    const double span = opt.depth_max_mm - opt.depth_min_mm;
    const double covered = std::max(0.0, std::min(rep.depth_max_seen_mm, opt.depth_max_mm) -
                                             std::max(rep.depth_min_seen_mm, opt.depth_min_mm));
    const std::string depth_what = "the wand spanned depths " + fmt(rep.depth_min_seen_mm, 0) + "-" +
                                   fmt(rep.depth_max_seen_mm, 0) + " mm, " + fmt(100 * covered / span, 0) +
                                   "% of the working depth " + fmt(opt.depth_min_mm, 0) + "-" + fmt(opt.depth_max_mm, 0) + " mm";
    if (span > 0 && covered / span < opt.min_depth_coverage)
        throw CalibrationRefused(depth_what + ", less than " + fmt(100 * opt.min_depth_coverage, 0) +
                                 "%: wave the wand nearer to and farther from the cameras");
    if (span > 0 && covered / span < opt.warn_coverage)
        rep.warnings.push_back(depth_what + " (less than " + fmt(100 * opt.warn_coverage, 0) + "%)");
    if (!opt.refine_intrinsics)
        rep.warnings.push_back("intrinsics held at the values given (use --refine-intrinsics to refine them)");
    return out;
}

WandCalibration calibrateRigWand(std::size_t frames, const FrameReader& read, const WandSpec& spec,
                                 const std::map<std::string, camera::Intrinsics>& intrinsics,
                                 const WandCalibrationOptions& opt, const Progress& progress) {
    validate(spec, "wand");
    std::vector<WandDetection> dets;
    std::vector<std::string> rejected;
    const int total = static_cast<int>(frames);
    for (std::size_t v = 0; v < frames; ++v) {
        if (progress) progress("detect", static_cast<int>(v), total);
        const auto images = read(v);
        for (const auto& [camera, image] : images) {
            const auto it = intrinsics.find(camera);
            if (it == intrinsics.end())
                throw ConfigError("frame " + std::to_string(v) + " in " + camera,
                                  "no intrinsics for this camera (expected one of the calibrated cameras)");
            if (image.width != it->second.width || image.height != it->second.height)
                throw ConfigError("frame " + std::to_string(v) + " in " + camera,
                                  "image is " + std::to_string(image.width) + " x " + std::to_string(image.height) +
                                      ", the intrinsics are for " + std::to_string(it->second.width) + " x " +
                                      std::to_string(it->second.height));
            auto s = detectWand(image, it->second, spec, opt.detection, opt.collinear_tol_px);
            if (!s.detection) {
                rejected.push_back("frame " + std::to_string(v) + " in " + camera + ": " + s.reason);
                continue;
            }
            s.detection->camera = camera;
            s.detection->frame = static_cast<int>(v);
            dets.push_back(*s.detection);
        }
    }
    if (progress) progress("detect", total, total);
    return calibrateRigWandFromDetections(dets, total, spec, intrinsics, opt, progress, rejected);
}

config::Json toJson(const WandCalibrationReport& r) {
    config::Json j;
    const auto num = [](double v) { return std::isfinite(v) ? config::Json(v) : config::Json(nullptr); };
    for (const auto& [k, v] : r.camera_rms_px) j["camera_rms_px"][k] = num(v);
    for (const auto& [k, v] : r.camera_frames) j["camera_frames"][k] = v;
    for (const auto& [k, v] : r.essential_inliers) j["essential_inliers"][k] = v;
    for (const auto& [k, v] : r.image_coverage) j["image_coverage"][k] = v;
    j["ba_rms_px"] = r.ba_rms_px;
    j["ba_iterations"] = r.ba_iterations;
    j["frames_total"] = r.frames_total;
    j["frames_used"] = r.frames_used;
    j["frames_rejected"] = r.frames_total - r.frames_used;
    j["rejected"] = r.rejected;
    j["warnings"] = r.warnings;
    j["wand_length_mm"] = r.wand_length_mm;
    j["wand_length_error_mm"] = {{"mean", r.length_error_mean_mm},
                                 {"std", r.length_error_std_mm},
                                 {"worst", r.length_error_worst_mm}};
    j["depth_range_mm"] = {num(r.depth_min_seen_mm), num(r.depth_max_seen_mm)};
    j["intrinsics_refined"] = r.intrinsics_refined;
    return j;
}

camera::Intrinsics nominalIntrinsics(int width, int height, double focal_px) {
    if (!(width > 0 && height > 0 && focal_px > 0))
        throw Error("nominalIntrinsics: image size and focal length must be positive");
    camera::Intrinsics in;
    in.K << focal_px, 0, (width - 1) / 2.0, 0, focal_px, (height - 1) / 2.0, 0, 0, 1;
    in.width = width;
    in.height = height;
    return in;
}

// ---- frames on disk -------------------------------------------------------------------------

FrameFolder openFrameFolder(const std::filesystem::path& dir) {
    FrameFolder ff;
    ff.dir = dir;
    ff.indices = frame_io::listFrameIndices(dir);
    if (ff.indices.empty()) throw ConfigError(dir.string(), "no frames NNNNNN_<camera>.png in this folder");
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (name.size() > 11 && name.find('_') == 6 && e.path().extension() == ".png")
            ff.cameras.insert(name.substr(7, name.size() - 11));
    }
    return ff;
}

std::map<std::string, Image> FrameFolder::read(std::size_t v) const {
    std::map<std::string, Image> out;
    for (const auto& cam : cameras) {
        const auto path = frame_io::framePath(dir, indices.at(v), cam);
        if (std::filesystem::exists(path)) out[cam] = frame_io::readImage(path);
    }
    return out;
}

SimulatedWandFrames writeSimulatedWandFrames(const std::filesystem::path& dir, const camera::CameraRig& rig,
                                             const WandSpec& spec, int n, std::uint64_t seed, const Progress& progress) {
    validate(spec, "wand");
    SimulatedWandFrames out;
    out.wand_to_world = image_simulation::wandPosesForCalibration(rig, spec.leds_mm, n, seed);
    image_simulation::ImageSimulatorSettings settings;  // the tracker's LED, sensor and noise defaults
    settings.led.diameter_mm = spec.led_diameter_mm;
    settings.seed = seed;
    const image_simulation::ImageSimulator sim(rig, settings);
    const auto tool = image_simulation::wandTool(spec.leds_mm);
    std::filesystem::create_directories(dir);
    saveWandSpec(spec, dir / "wand.json");
    camera::saveCalibration(rig, dir / "truth_calibration.json");
    config::Json poses = config::Json::array();
    for (std::size_t v = 0; v < out.wand_to_world.size(); ++v) {
        if (progress) progress("render", static_cast<int>(v), n);
        const auto r = sim.render({{tool, out.wand_to_world[v]}}, v);
        for (const auto& [cam, frame] : r.frames.cameras)
            if (frame.image) frame_io::writeImage(frame_io::framePath(dir, v, cam), *frame.image);
        config::Json m = config::Json::array();
        for (int i = 0; i < 4; ++i)
            for (int k = 0; k < 4; ++k) m.push_back(out.wand_to_world[v].matrix()(i, k));
        poses.push_back({{"frame", v}, {"wand_to_world", m}});
    }
    if (progress) progress("render", n, n);
    std::ofstream(dir / "truth_wand_poses.json") << std::setprecision(12) << poses.dump(2) << "\n";
    return out;
}

}  // namespace trident::camera_calibration
