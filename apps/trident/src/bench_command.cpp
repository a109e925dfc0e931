// trident bench tracking [--frames DIR --calibration CAL.json --tool T.json ...] [--mode full|roi] [--repeat N] [--json]
// trident bench accuracy [--frames N] [--seed S] [--calibration CAL.json] [--json]
// Speed as ratios against baselines measured in the same run; accuracy against simulated ground truth
// and the Cramer-Rao lower bound. With --calibration, the accuracy study is also tracked with that rig (the
// frames are still rendered with the simulator's true rig), side by side with the true rig's figures.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <cstring>
#include <optional>
#include <random>

#include "commands.hpp"
#include "trident/camera/calibration_file.hpp"
#include "trident/config/tool_file.hpp"
#include "trident/detection/opencv_baseline.hpp"
#include "trident/frame_io/frame_folder.hpp"
#include "trident/image_simulation/scene.hpp"
#include "trident/tracking/pipeline.hpp"
#include "trident/triangulation/crlb.hpp"

namespace trident::cli {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

double percentile(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const auto i = static_cast<std::size_t>(std::min<double>(static_cast<double>(v.size()) - 1, q * (v.size() - 1) + 0.5));
    return v[i];
}

struct Stats {
    std::size_t n = 0;
    double sum = 0, sum_sq = 0, worst = 0;
    void add(double e) {
        ++n;
        sum += e;
        sum_sq += e * e;
        worst = std::max(worst, e);
    }
    double rms() const { return n ? std::sqrt(sum_sq / n) : 0.0; }
    double mean() const { return n ? sum / n : 0.0; }
    double stddev() const { return n > 1 ? std::sqrt(std::max(0.0, (sum_sq - sum * sum / n) / (n - 1))) : 0.0; }
    json toJson() const { return {{"n", n}, {"rms_mm", rms()}, {"mean_mm", mean()}, {"std_mm", stddev()}, {"worst_mm", worst}}; }
};

// ---- bench tracking -------------------------------------------------------------------------

std::uint64_t byteSum(const FrameSet& f) {
    std::uint64_t s = 0;
    for (const auto& [name, cam] : f.cameras) {
        if (!cam.image) continue;
        const auto& b = cam.image->bytes;
        // Eight bytes at a time: the floor is the memory read, not the adds.
        std::size_t i = 0;
        std::uint64_t acc = 0;
        for (; i + 8 <= b.size(); i += 8) {
            std::uint64_t w;
            std::memcpy(&w, b.data() + i, 8);
            acc += (w & 0x00ff00ff00ff00ffull) + ((w >> 8) & 0x00ff00ff00ff00ffull);
        }
        for (; i < b.size(); ++i) s += b[i];
        for (int k = 0; k < 4; ++k) s += (acc >> (16 * k)) & 0xffff;
    }
    return s;
}

struct Timing {
    std::vector<double> samples;
    int tools_ok = 0, tools_total = 0;
};

Timing timePipeline(tracking::TrinocularPipeline& p, const std::vector<FrameSet>& frames, int repeat) {
    Timing t;
    p.process(frames[0]);  // warm-up (and the ROI mode's first full scan)
    for (int r = 0; r < repeat; ++r) {
        const FrameSet& f = frames[static_cast<std::size_t>(r) % frames.size()];
        const auto t0 = Clock::now();
        const auto out = p.process(f);
        t.samples.push_back(ms(Clock::now() - t0));
        for (const auto& tool : out.frame.tools) {
            ++t.tools_total;
            t.tools_ok += tool.status == ToolStatus::OK ? 1 : 0;
        }
    }
    return t;
}

int benchTracking(const std::string& dir, const std::string& cal, const std::vector<std::string>& tool_files,
                  const std::string& mode, int repeat, bool as_json) {
    camera::CameraRig rig;
    std::vector<ToolDefinition> tools;
    std::vector<FrameSet> frames;
    std::string source;
    if (!dir.empty()) {
        if (cal.empty() || tool_files.empty()) throw ConfigError("--frames", "recorded frames need --calibration and --tool");
        rig = camera::loadCalibration(cal);
        for (const auto& t : tool_files) tools.push_back(config::loadToolFile(t));
        std::vector<std::string> names;
        for (const auto& c : rig.cameras) names.push_back(c.name());
        const auto timing = frame_io::loadTiming(dir);
        for (const auto i : frame_io::listFrameIndices(dir)) {
            frames.push_back(frame_io::readTriplet(dir, i, names, {}, timing));
            if (frames.size() == 64) break;
        }
        if (frames.empty()) throw ConfigError(dir, "no frame triplets");
        source = dir;
    } else {
        const auto scene = image_simulation::defaultScene(3);
        rig = scene.rig;
        tools = scene.tools;
        const image_simulation::ImageSimulator sim(scene.rig, scene.image);
        // Consecutive frames of the pivoting motion, played forwards then backwards: no jumps, so
        // the ROI mode sees the motion it is made for.
        for (std::uint64_t i = 0; i < 16; ++i) frames.push_back(sim.render(scene.placed(i), i).frames);
        for (std::size_t i = frames.size() - 1; i-- > 1;) frames.push_back(frames[i]);
        source = "simulated: 2 tools (7 LEDs), 3 spurious blobs per camera, 2048x1088 8-bit";
    }
    // The floor: reading the three frames once.
    std::vector<double> floor;
    volatile std::uint64_t sink = 0;
    for (int r = 0; r < std::max(repeat, 50); ++r) {
        const auto t0 = Clock::now();
        sink = sink + byteSum(frames[static_cast<std::size_t>(r) % frames.size()]);
        floor.push_back(ms(Clock::now() - t0));
    }
    tracking::PipelineSettings settings;
    settings.roi_mode = mode == "roi";
    tracking::TrinocularPipeline pipeline(rig, tools, settings);
    const Timing ours = timePipeline(pipeline, frames, repeat);
    detection::setOpenCvThreads(1);  // one core, like the pipeline
    tracking::PipelineSettings baseline_settings;
    baseline_settings.opencv_detection = true;
    tracking::TrinocularPipeline baseline(rig, tools, baseline_settings);
    const Timing cv = timePipeline(baseline, frames, std::max(5, repeat / 20));

    const double median = percentile(ours.samples, 0.5), p99 = percentile(ours.samples, 0.99);
    const double floor_ms = percentile(floor, 0.5), cv_ms = percentile(cv.samples, 0.5);
    json out{{"mode", mode},
             {"source", source},
             {"frames", frames.size()},
             {"repeat", repeat},
             {"triplet_ms", {{"median", median}, {"p99", p99}}},
             {"p99_over_median", p99 / median},
             {"scan_floor_ms", floor_ms},
             {"opencv_baseline_ms", cv_ms},
             {"ratio_vs_floor", median / floor_ms},
             {"speedup_vs_opencv", cv_ms / median},
             {"hz", 1000.0 / median},
             {"tools_ok_fraction", ours.tools_total ? double(ours.tools_ok) / ours.tools_total : 0.0},
             {"baseline_tools_ok_fraction", cv.tools_total ? double(cv.tools_ok) / cv.tools_total : 0.0}};
    if (as_json) {
        std::cout << out.dump(2) << "\n";
    } else {
        std::cout << std::fixed << std::setprecision(3) << "mode " << mode << ", " << source << "\n"
                  << "  triplet   median " << median << " ms, p99 " << p99 << " ms (" << 1000.0 / median << " Hz)\n"
                  << "  scan floor " << floor_ms << " ms  -> ratio " << median / floor_ms << "\n"
                  << "  OpenCV baseline " << cv_ms << " ms -> speed-up " << cv_ms / median << "x\n";
    }
    return kOk;
}

// ---- bench accuracy -------------------------------------------------------------------------

// A pose whose markers every camera sees: position through a random middle-camera pixel at a random
// depth of the working volume, the template facing the rig within +/- 35 degrees.
Eigen::Isometry3d randomVisiblePose(const camera::CameraRig& rig, const ToolDefinition& tool, std::mt19937_64& rng,
                                    double depth_min, double depth_max) {
    const auto& mid = rig.at(camera::kMiddle);
    std::uniform_real_distribution<double> uu(0.1, 0.9), uz(depth_min, depth_max), ua(-35.0, 35.0), us(-180.0, 180.0);
    for (int attempt = 0; attempt < 1000; ++attempt) {
        const double z = uz(rng);
        const Eigen::Vector2d px(uu(rng) * mid.intrinsics().width, uu(rng) * mid.intrinsics().height);
        const Eigen::Vector3d ray = mid.worldRay(px);
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.translation() = ray * (z / ray.z());
        pose.linear() = simulation::rotationFromEulerDeg({180.0 + ua(rng), ua(rng), us(rng)});
        bool seen = true;
        for (const auto& m : tool.markers) {
            const Eigen::Vector3d x = pose * m;
            for (const auto& cam : rig.cameras) seen = seen && cam.isInFront(x, 10.0) && cam.isInImage(cam.project(x), 15.0);
        }
        if (seen) return pose;
    }
    throw Error("bench accuracy: no visible pose found for " + tool.name);
}

struct TruthIndex {
    const image_simulation::TripletTruth& truth;
    // The true marker nearest to a world point, if within `radius`.
    const image_simulation::MarkerTruth* nearest(const Eigen::Vector3d& x, double radius) const {
        const image_simulation::MarkerTruth* best = nullptr;
        double d = radius;
        for (const auto& m : truth.markers) {
            const double e = (m.world - x).norm();
            if (e < d) {
                d = e;
                best = &m;
            }
        }
        return best;
    }
};

// Marker errors of one pipeline's trinocular points against the truth, and the errors of the distances
// between the points of one frame (which do not depend on where the world frame is).
struct MarkerAccuracy {
    Stats tri, distance, tip;
    int unmatched = 0;

    void add(const tracking::PipelineFrame& out, const TruthIndex& ti) {
        std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> found;  // measured, true
        for (const auto& m : out.matches.points) {
            if (m.group >= 0 || m.views() != 3) continue;
            const auto* truth = ti.nearest(m.point.point, 3.0);
            if (!truth) {
                ++unmatched;
                continue;
            }
            tri.add((m.point.point - truth->world).norm());
            found.emplace_back(m.point.point, truth->world);
        }
        for (std::size_t i = 0; i < found.size(); ++i)
            for (std::size_t j = i + 1; j < found.size(); ++j)
                distance.add(std::abs((found[i].first - found[j].first).norm() -
                                      (found[i].second - found[j].second).norm()));
    }
    json toJson() const {
        return {{"points", tri.n},          {"rms_mm", tri.rms()},
                {"mean_mm", tri.mean()},    {"std_mm", tri.stddev()},
                {"worst_mm", tri.worst},    {"distance_rms_mm", distance.rms()},
                {"distance_worst_mm", distance.worst}, {"tip_rms_mm", tip.rms()},
                {"tip", tip.toJson()},      {"unmatched_points", unmatched}};
    }
};

// The calibrated rig must hold every simulated camera, with the same image size.
camera::CameraRig loadCalibratedRig(const std::string& path, const camera::CameraRig& truth) {
    auto rig = camera::loadCalibration(path);
    camera::CameraRig ordered;
    for (const auto& t : truth.cameras) {
        const auto* c = rig.find(t.name());
        if (!c) throw ConfigError(path, "no camera \"" + t.name() + "\"; the simulated rig has left, middle and right");
        if (c->intrinsics().width != t.intrinsics().width || c->intrinsics().height != t.intrinsics().height)
            throw ConfigError(path, "camera " + t.name() + ": image_size " + std::to_string(c->intrinsics().width) +
                                        " x " + std::to_string(c->intrinsics().height) + ", the simulated rig's is " +
                                        std::to_string(t.intrinsics().width) + " x " +
                                        std::to_string(t.intrinsics().height));
        ordered.cameras.push_back(*c);  // the simulator's camera order, as the matcher expects
    }
    return ordered;
}

int benchAccuracy(int frames, std::uint64_t seed, bool as_json, const std::string& calibration) {
    auto scene = image_simulation::defaultScene(0, seed);
    const auto& rig = scene.rig;
    std::optional<tracking::TrinocularPipeline> calibrated;
    if (!calibration.empty()) calibrated.emplace(loadCalibratedRig(calibration, rig), scene.tools);
    const image_simulation::ImageSimulator sim(rig, scene.image);
    tracking::TrinocularPipeline pipeline(rig, scene.tools, {});
    MarkerAccuracy true_acc, cal_acc;
    std::mt19937_64 rng(seed);
    const std::vector<std::pair<std::string, std::pair<std::size_t, std::size_t>>> pairs = {
        {"left-middle", {0, 1}}, {"middle-right", {1, 2}}, {"left-right", {0, 2}}};

    // Two LEDs are one blob in a camera when the noise-free signal between their discs stays above the
    // detector's contrast threshold less 3 sigma of read noise (noise can then bridge the weakest pixel).
    const auto& detection = pipeline.settings().detection;
    const double read_noise = scene.image.sensor.read_noise_dn;
    const double contrast = detection.threshold_mode == detection::ThresholdMode::Auto
                                ? std::max(detection.auto_k * read_noise, detection.auto_min_contrast)
                                : detection.threshold - scene.image.sensor.background_dn;
    const double join_dn = contrast - 3.0 * read_noise;
    const auto joined = [&](const image_simulation::TripletTruth& truth, const image_simulation::MarkerTruth& m,
                            const camera::CameraModel& cam) {
        for (const auto& q : truth.markers) {
            if (&q != &m && q.visible.at(cam.name()) && sim.bridgeSignalDn(cam, m.world, q.world) > join_dn) return true;
        }
        return false;
    };
    const auto joinedAnywhere = [&](const image_simulation::TripletTruth& truth, const image_simulation::MarkerTruth& m) {
        return std::any_of(rig.cameras.begin(), rig.cameras.end(), [&](const auto& cam) { return joined(truth, m, cam); });
    };

    // The bound's figures cover the points resolved as their own blob in every view; a point whose
    // LED shares a blob with another LED in some view carries that blob's centroid bias (reported apart).
    Stats tri, centroid, merged, all;
    Stats ok_pose_worst_marker;  // per OK tool pose: its worst marker position error
    std::map<std::string, Stats> pair_stats;
    double crlb_trace_sum = 0.0;
    std::size_t crlb_n = 0;
    // The centroid noise falls with the blob's size, so with depth: the bound takes each point's noise
    // from the points of its depth band (world z = depth from the middle camera).
    constexpr double kNearMm = 540.0, kFarMm = 1380.0;
    constexpr int kDepthBands = 12;
    const auto band = [&](const Eigen::Vector3d& x) {
        return std::clamp(static_cast<int>((x.z() - kNearMm) / (kFarMm - kNearMm) * kDepthBands), 0, kDepthBands - 1);
    };
    std::vector<Stats> centroid_by_band(kDepthBands);
    std::vector<Eigen::Vector3d> points_for_bound;  // true points
    int mismatched = 0, dropped_views = 0;
    std::uint64_t index = 0;
    auto render = [&](const std::vector<image_simulation::PlacedTool>& placed, const image_simulation::Faults& faults) {
        return sim.render(placed, index++, faults);
    };
    // 1. Marker RMS over the working volume, trinocular and per pair.
    for (int f = 0; f < frames; ++f) {
        std::vector<image_simulation::PlacedTool> placed;
        for (const auto& t : scene.tools) placed.push_back({t, randomVisiblePose(rig, t, rng, kNearMm, kFarMm)});
        const auto r = render(placed, {});
        const auto out = pipeline.process(r.frames);
        const TruthIndex ti{r.truth};
        for (const auto& t : out.frame.tools) {
            if (!t.pose || t.status != ToolStatus::OK) continue;
            const auto& tool = *std::find_if(scene.tools.begin(), scene.tools.end(), [&](const auto& d) { return d.name == t.name; });
            double worst = 0.0;
            for (const auto& m : tool.markers)
                worst = std::max(worst, (t.pose->applyToPoint(m) - r.truth.tool_poses.at(t.name) * m).norm());
            ok_pose_worst_marker.add(worst);
        }
        true_acc.add(out, ti);
        if (calibrated) cal_acc.add(calibrated->process(r.frames), ti);
        dropped_views += out.matches.dropped_views;
        for (const auto& m : out.matches.points) {
            if (m.group >= 0 || m.views() != 3) continue;
            const auto* truth = ti.nearest(m.point.point, 3.0);
            if (!truth) {
                ++mismatched;
                continue;
            }
            const double error = (m.point.point - truth->world).norm();
            all.add(error);
            if (joinedAnywhere(r.truth, *truth)) {
                merged.add(error);
                continue;
            }
            tri.add(error);
            for (std::size_t c = 0; c < 3; ++c) {
                const auto& cam = rig.cameras[c];
                const Eigen::Vector2d d = out.cameras.at(cam.name()).detections[static_cast<std::size_t>(m.detection[c])];
                const Eigen::Vector2d e = d - truth->pixel.at(cam.name());
                for (const double v : {e.x(), e.y()}) {
                    centroid.add(v);
                    centroid_by_band[static_cast<std::size_t>(band(truth->world))].add(v);
                }
            }
            points_for_bound.push_back(truth->world);
            for (const auto& [name, ab] : pairs) {
                std::vector<triangulation::Observation> obs;
                for (auto c : {ab.first, ab.second}) {
                    obs.push_back({c, out.cameras.at(rig.cameras[c].name()).detections[static_cast<std::size_t>(m.detection[c])]});
                }
                const auto p = triangulation::triangulate(rig.cameras, obs);
                if (p.ok()) pair_stats[name].add((p.point - truth->world).norm());
            }
        }
    }
    // The bound from the measured centroid noise (per-coordinate RMS, bias included), per depth band.
    const double sigma = centroid.rms();
    double crlb_flat_sum = 0.0;
    for (const auto& x : points_for_bound) {
        const auto flat = triangulation::cramerRaoBound(rig.cameras, x, sigma);
        if (flat.valid) crlb_flat_sum += flat.covariance.trace();
        const auto b = triangulation::cramerRaoBound(rig.cameras, x, centroid_by_band[static_cast<std::size_t>(band(x))].rms());
        if (b.valid) {
            crlb_trace_sum += b.covariance.trace();
            ++crlb_n;
        }
    }
    const double crlb_rms = crlb_n ? std::sqrt(crlb_trace_sum / crlb_n) : 0.0;
    const double crlb_flat_rms = crlb_n ? std::sqrt(crlb_flat_sum / crlb_n) : 0.0;
    json sigma_by_depth = json::array();
    for (int k = 0; k < kDepthBands; ++k) {
        const double lo = kNearMm + (kFarMm - kNearMm) * k / kDepthBands, hi = kNearMm + (kFarMm - kNearMm) * (k + 1) / kDepthBands;
        sigma_by_depth.push_back({{"depth_mm", {lo, hi}}, {"samples", centroid_by_band[static_cast<std::size_t>(k)].n},
                                  {"sigma_px", centroid_by_band[static_cast<std::size_t>(k)].rms()}});
    }

    // 2. The epipolar trap: markers coplanar with the optical centres (all on the bar's line).
    int trap_tri = 0, trap_bin = 0, trap_points = 0;
    {
        std::uniform_real_distribution<double> ux(-150, 150), uy(-120, 120), uz(700, 1100), us(0.85, 1.2);
        for (int f = 0; f < std::max(20, frames / 20); ++f) {
            ToolDefinition trap;
            trap.name = "trap";
            const double y0 = uy(rng), z0 = uz(rng);
            while (trap.markers.size() < 4) {
                const double s = us(rng);
                const Eigen::Vector3d p(ux(rng), y0 * s, z0 * s);
                bool seen = true;
                for (const auto& cam : rig.cameras) seen = seen && cam.isInImage(cam.project(p), 15.0);
                bool apart = true;
                for (const auto& q : trap.markers) apart = apart && (q - p).norm() > 20.0;
                if (seen && apart) trap.markers.push_back(p);
            }
            const auto r = render({{trap, Eigen::Isometry3d::Identity()}}, {});
            auto out = pipeline.process(r.frames);
            std::vector<std::vector<Eigen::Vector2d>> det(3);
            for (std::size_t c = 0; c < 3; ++c) det[c] = out.cameras.at(rig.cameras[c].name()).detections;
            const TruthIndex ti{r.truth};
            for (const auto& m : out.matches.points) {
                if (m.group < 0 && m.views() == 3) {
                    ++trap_points;
                    if (!ti.nearest(m.point.point, 3.0)) ++trap_tri;
                }
            }
            for (const auto& m : matching::matchPairNearest(rig, det, 0, 1).points) {
                if (!ti.nearest(m.point.point, 3.0)) ++trap_bin;
            }
        }
    }
    // 3. One camera blocked: every tool still tracked (DEGRADED), marker RMS from the other two.
    // A tool-frame that is not DEGRADED is "unobservable" when one of its LEDs cannot be seen as its own
    // blob in one of the two remaining cameras: out of the image, or joined to another LED's disc there.
    const auto unobservable = [&](const image_simulation::TripletTruth& truth, const std::string& tool,
                                  const std::string& blocked_camera) {
        for (const auto& cam : rig.cameras) {
            if (cam.name() == blocked_camera) continue;
            for (const auto& m : truth.markers) {
                if (m.tool == tool && (!m.visible.at(cam.name()) || joined(truth, m, cam))) return true;
            }
        }
        return false;
    };
    json blocked = json::object(), blocked_tracked = json::object(), blocked_statuses = json::object(),
         blocked_observable = json::object(), blocked_unobservable = json::object();
    for (const auto& cam : rig.cameras) {
        image_simulation::Faults faults;
        faults.blocked_cameras = {cam.name()};
        Stats s;
        int tracked = 0, total = 0, not_observable = 0;
        for (int f = 0; f < std::max(20, frames / 5); ++f) {
            std::vector<image_simulation::PlacedTool> placed;
            for (const auto& t : scene.tools) placed.push_back({t, randomVisiblePose(rig, t, rng, 600.0, 1200.0)});
            const auto r = render(placed, faults);
            const auto out = pipeline.process(r.frames);
            for (const auto& t : out.frame.tools) {
                ++total;
                auto& count = blocked_statuses[cam.name()][std::string(toString(t.status))];
                count = count.is_null() ? 1 : count.get<int>() + 1;
                if (t.status == ToolStatus::DEGRADED) {
                    ++tracked;
                } else if (unobservable(r.truth, t.name, cam.name())) {
                    ++not_observable;
                }
                if (!t.pose || t.status != ToolStatus::DEGRADED) continue;
                for (const auto& tool : scene.tools) {
                    if (tool.name != t.name) continue;
                    const Eigen::Isometry3d truth = r.truth.tool_poses.at(t.name);
                    for (const auto& m : tool.markers) s.add((t.pose->applyToPoint(m) - truth * m).norm());
                }
            }
        }
        blocked[cam.name()] = s.rms();
        blocked_tracked[cam.name()] = total ? double(tracked) / total : 0.0;
        blocked_unobservable[cam.name()] = not_observable;
        blocked_observable[cam.name()] = total > not_observable ? double(tracked) / (total - not_observable) : 0.0;
    }
    // 4. Tool-tip RMS of the T-type handpiece at 900 mm.
    Stats tip;
    {
        const ToolDefinition& hp = scene.tools[0];
        for (int f = 0; f < std::max(20, frames / 2); ++f) {
            const auto pose = randomVisiblePose(rig, hp, rng, 900.0, 900.0);
            const auto r = render({{hp, pose}}, {});
            const auto out = pipeline.process(r.frames);
            for (const auto& t : out.frame.tools) {
                if (t.name == hp.name && t.pose && t.status == ToolStatus::OK)
                    tip.add((t.pose->applyToPoint(*hp.tip) - pose * *hp.tip).norm());
            }
            if (!calibrated) continue;
            for (const auto& t : calibrated->process(r.frames).frame.tools) {
                if (t.name == hp.name && t.pose && t.status == ToolStatus::OK)
                    cal_acc.tip.add((t.pose->applyToPoint(*hp.tip) - pose * *hp.tip).norm());
            }
        }
    }
    json out{{"frames", frames},
             {"seed", seed},
             {"points", tri.n},
             {"rms_mm", tri.rms()},
             {"mean_mm", tri.mean()},
             {"std_mm", tri.stddev()},
             {"worst_mm", tri.worst},
             {"centroid_sigma_px", sigma},
             {"crlb_rms_mm", crlb_rms},
             {"centroid_sigma_by_depth", sigma_by_depth},
             {"crlb_one_sigma_rms_mm", crlb_flat_rms},  // the bound with one noise figure for every depth
             {"ratio_to_crlb", crlb_rms > 0 ? tri.rms() / crlb_rms : 0.0},
             {"unmatched_points", mismatched},
             // Points whose LED shares a blob with another LED in some view, and all points together.
             {"merged_blob_points", {{"points", merged.n}, {"rms_mm", merged.rms()}, {"worst_mm", merged.worst}}},
             {"all_points", {{"points", all.n}, {"rms_mm", all.rms()}, {"worst_mm", all.worst}}},
             {"join_signal_dn", join_dn},
             {"ok_poses_worst_marker", ok_pose_worst_marker.toJson()},
             {"triples_with_dropped_view", dropped_views},
             {"pair_rms_mm", json::object()},
             {"mismatches", {{"trinocular", trap_tri}, {"binocular", trap_bin}, {"trap_points", trap_points}}},
             {"blocked_camera_rms_mm", blocked},
             {"blocked_camera_tracked_fraction", blocked_tracked},
             {"blocked_camera_statuses", blocked_statuses},
             // Tool-frames lost because an LED joined another's blob or left the image in a remaining camera.
             {"blocked_camera_unobservable", blocked_unobservable},
             {"blocked_camera_tracked_fraction_of_observable", blocked_observable},
             {"tip_rms_mm", tip.rms()},
             {"tip", tip.toJson()},
             {"parameters",
              {{"rig", "collinear, 250 mm baseline, verged at 900 mm, 2048x1088, f = 16 mm, 5.5 um"},
               {"led_diameter_mm", scene.image.led.diameter_mm},
               {"led_peak_dn", scene.image.led.peak_dn},
               {"blur_sigma_px", scene.image.led.blur_sigma_px},
               {"background_dn", scene.image.sensor.background_dn},
               {"read_noise_dn", scene.image.sensor.read_noise_dn},
               {"depth_mm", {540, 1380}}}}};
    for (const auto& [name, s] : pair_stats) out["pair_rms_mm"][name] = s.rms();
    out["distance_rms_mm"] = true_acc.distance.rms();
    if (calibrated) {
        true_acc.tip = tip;
        out["calibrated"] = cal_acc.toJson();
        out["calibrated"]["calibration"] = calibration;
        out["true_rig"] = true_acc.toJson();
        out["parameters"]["calibration"] = calibration;
    }
    if (as_json) {
        std::cout << out.dump(2) << "\n";
    } else {
        std::cout << std::fixed << std::setprecision(4) << "frames " << frames << ", " << tri.n << " marker points resolved in every view\n"
                  << "  trinocular RMS " << tri.rms() << " mm (mean " << tri.mean() << ", std " << tri.stddev()
                  << ", worst " << tri.worst << "), CRLB " << crlb_rms << " mm, ratio " << out["ratio_to_crlb"].get<double>()
                  << "\n  centroid noise " << sigma << " px\n"
                  << "  points sharing a blob with another LED in some view: " << merged.n << ", RMS " << merged.rms()
                  << " mm, worst " << merged.worst << " (all points: RMS " << all.rms() << " mm)\n"
                  << "  OK tool poses: " << ok_pose_worst_marker.n << ", worst marker error RMS "
                  << ok_pose_worst_marker.rms() << " mm, largest " << ok_pose_worst_marker.worst << " mm\n";
        for (const auto& [name, s] : pair_stats) std::cout << "  pair " << name << " RMS " << s.rms() << " mm\n";
        std::cout << "  epipolar trap: trinocular mismatches " << trap_tri << ", binocular " << trap_bin << " of "
                  << trap_points << " points\n";
        for (const auto& cam : rig.cameras)
            std::cout << "  " << cam.name() << " blocked: RMS " << blocked[cam.name()].get<double>() << " mm, tracked "
                      << blocked_tracked[cam.name()].get<double>() * 100 << "%, of the observable "
                      << blocked_observable[cam.name()].get<double>() * 100 << "% ("
                      << blocked_unobservable[cam.name()].get<int>() << " unobservable)\n";
        std::cout << "  handpiece tip RMS at 900 mm " << tip.rms() << " mm (" << tip.n << " poses)\n";
        if (calibrated) {
            const auto row = [](const char* what, double a, double b) {
                std::cout << "    " << std::left << std::setw(34) << what << std::right << std::setw(10) << a
                          << std::setw(12) << b << "\n";
            };
            std::cout << "  tracked with the true rig and with " << calibration << ":\n    " << std::left
                      << std::setw(34) << "" << std::right << std::setw(10) << "true rig" << std::setw(12)
                      << "calibrated" << "\n";
            row("marker RMS (mm)", true_acc.tri.rms(), cal_acc.tri.rms());
            row("marker worst (mm)", true_acc.tri.worst, cal_acc.tri.worst);
            row("inter-marker distance RMS (mm)", true_acc.distance.rms(), cal_acc.distance.rms());
            row("tip RMS at 900 mm (mm)", tip.rms(), cal_acc.tip.rms());
            std::cout << "    " << std::left << std::setw(34) << "points (unmatched)" << std::right << std::setw(10)
                      << (std::to_string(true_acc.tri.n) + " (" + std::to_string(true_acc.unmatched) + ")")
                      << std::setw(12) << (std::to_string(cal_acc.tri.n) + " (" + std::to_string(cal_acc.unmatched) + ")")
                      << "\n";
        }
    }
    return kOk;
}

}  // namespace

Runner addBenchCommand(CLI::App& app) {
    struct Options {
        std::string frames_dir, calibration, mode = "full";
        std::vector<std::string> tools;
        int repeat = 200;
        int frames = 1000;
        std::uint64_t seed = 1;
        bool json = false;
    };
    auto opt = std::make_shared<Options>();
    auto* bench = app.add_subcommand("bench", "Speed and accuracy studies");
    bench->require_subcommand(1);
    auto* tracking = bench->add_subcommand("tracking", "Per-triplet tracking time against the scan floor and OpenCV");
    tracking->add_option("--frames", opt->frames_dir, "Recorded triplets (default: simulated frames)")
        ->check(CLI::ExistingDirectory);
    tracking->add_option("--calibration", opt->calibration, "Calibration of recorded frames")->check(CLI::ExistingFile);
    tracking->add_option("--tool", opt->tools, "Tool definitions of recorded frames");
    tracking->add_option("--mode", opt->mode, "full or roi")->check(CLI::IsMember({"full", "roi"}));
    tracking->add_option("--repeat", opt->repeat, "Timed triplets")->check(CLI::Range(10, 1000000));
    tracking->add_flag("--json", opt->json, "JSON on stdout");
    auto* accuracy = bench->add_subcommand("accuracy", "3D accuracy against ground truth and the Cramer-Rao bound");
    accuracy->add_option("--frames", opt->frames, "Simulated frames over the working volume")->check(CLI::Range(10, 1000000));
    accuracy->add_option("--seed", opt->seed, "Random seed");
    accuracy->add_option("--calibration", opt->calibration,
                         "Also track with this calibration (e.g. from calibrate cameras --wand), beside the true rig")
        ->check(CLI::ExistingFile);
    accuracy->add_flag("--json", opt->json, "JSON on stdout");
    return [opt, tracking]() -> int {
        if (tracking->parsed())
            return benchTracking(opt->frames_dir, opt->calibration, opt->tools, opt->mode, opt->repeat, opt->json);
        return benchAccuracy(opt->frames, opt->seed, opt->json, opt->calibration);
    };
}

}  // namespace trident::cli
