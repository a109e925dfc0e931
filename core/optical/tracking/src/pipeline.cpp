#include "trident/tracking/pipeline.hpp"

#include <algorithm>
#include <cstdio>
#include <map>

#include "trident/detection/opencv_baseline.hpp"
#include "trident/tool_identification/identification.hpp"
#include "trident/tool_identification/tool_set_validation.hpp"

namespace trident::tracking {
namespace {

double millis(const Timestamp& a, const Timestamp& b) {
    return std::chrono::duration<double, std::milli>(a.time - b.time).count();
}

}  // namespace

TrinocularPipeline::TrinocularPipeline(camera::CameraRig rig, std::vector<ToolDefinition> tools,
                                       PipelineSettings settings)
    : rig_(std::move(rig)), tools_(std::move(tools)), settings_(settings) {
    if (const std::string bad = settings_.detection.validate(); !bad.empty())
        throw ConfigError("detection", bad);
    for (std::size_t c = 0; c < rig_.cameras.size(); ++c) detectors_.emplace_back(settings_.detection);
    const auto check = tool_identification::validateToolSet(tools_, settings_.identification_tolerance_mm);
    if (!check.ok) {
        std::string why;
        for (const auto& r : check.reasonMessages()) why += (why.empty() ? "" : "; ") + r;
        throw ConfigError("tools", "the tool set cannot be tracked reliably: " + why);
    }
}

TrinocularPipeline::~TrinocularPipeline() = default;
TrinocularPipeline::TrinocularPipeline(TrinocularPipeline&&) noexcept = default;

void TrinocularPipeline::reset() { last_poses_.clear(); }

void TrinocularPipeline::checkCameras(const FrameSet& frames, PipelineFrame& out,
                                      std::vector<const Image*>& images) const {
    // The trigger index most cameras agree on, and the median timestamp of those.
    std::map<std::uint64_t, int> votes;
    for (const auto& cam : rig_.cameras) {
        const auto it = frames.cameras.find(cam.name());
        if (it != frames.cameras.end() && it->second.image) ++votes[it->second.trigger_index];
    }
    std::uint64_t trigger = frames.trigger_index;
    int best = 0;
    for (const auto& [t, n] : votes) {
        if (n > best) {
            best = n;
            trigger = t;
        }
    }
    std::vector<Timestamp> stamps;
    for (const auto& [name, f] : frames.cameras) {
        if (f.image && f.trigger_index == trigger) stamps.push_back(f.timestamp);
    }
    std::sort(stamps.begin(), stamps.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
    const Timestamp median = stamps.empty() ? Timestamp{} : stamps[stamps.size() / 2];
    out.frame.timestamp = {median.time, trigger};

    images.assign(rig_.cameras.size(), nullptr);
    for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
        const auto& cam = rig_.cameras[c];
        CameraReport& report = out.cameras[cam.name()];
        const auto it = frames.cameras.find(cam.name());
        if (it == frames.cameras.end() || !it->second.image) {
            report.status = CameraStatus::MISSING;
            report.message = it == frames.cameras.end() || it->second.error.empty() ? "no frame" : it->second.error;
            continue;
        }
        const CameraFrame& f = it->second;
        const Image& img = *f.image;
        if (img.width != cam.intrinsics().width || img.height != cam.intrinsics().height) {
            report.status = CameraStatus::MISSING;
            report.message = "image is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                             ", the calibration expects " + std::to_string(cam.intrinsics().width) + "x" +
                             std::to_string(cam.intrinsics().height);
            continue;
        }
        if (f.trigger_index != trigger) {
            report.status = CameraStatus::DESYNC;
            report.message = "trigger index " + std::to_string(f.trigger_index) + ", the others " +
                             std::to_string(trigger);
            continue;
        }
        if (std::abs(millis(f.timestamp, median)) > settings_.desync_tolerance_ms) {
            report.status = CameraStatus::DESYNC;
            char offset[32];
            std::snprintf(offset, sizeof offset, "%+.2f", millis(f.timestamp, median));
            report.message = std::string("timestamp ") + offset + " ms from the others";
            continue;
        }
        report.status = CameraStatus::OK;
        images[c] = &img;
    }
}

void TrinocularPipeline::detect(const std::vector<const Image*>& images, PipelineFrame& out) {
    // ROI windows only while every tool is tracked: a tool that is not must be searched for.
    const bool roi = settings_.roi_mode && last_poses_.size() == tools_.size();
    int seeing = 0;
    for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
        if (!images[c]) continue;
        CameraReport& report = out.cameras[rig_.cameras[c].name()];
        detection::DetectionResult result;
        if (settings_.opencv_detection) {
            result = detection::detectOpenCV(*images[c], settings_.detection);
        } else if (roi) {
            std::vector<Eigen::Vector2d> predictions;
            for (const auto& tool : tools_) {
                const auto pose = last_poses_.find(tool.name);
                if (pose == last_poses_.end()) continue;
                for (const auto& m : tool.markers) {
                    const Eigen::Vector3d x = pose->second * m;
                    if (rig_.cameras[c].isInFront(x, 1.0)) predictions.push_back(rig_.cameras[c].project(x));
                }
            }
            result = detectors_[c].detectTracked(*images[c], predictions);
        } else {
            result = detectors_[c].detect(*images[c]);
        }
        report.full_scan = result.full_scan;
        switch (result.status) {
            case detection::DetectionStatus::OK:
                for (const auto& b : result.blobs) {
                    report.detections.push_back(b.centre);
                    report.blob_radii.push_back(0.5 * b.major);
                }
                ++seeing;
                break;
            case detection::DetectionStatus::NO_BLOBS: break;
            case detection::DetectionStatus::SATURATED:
            case detection::DetectionStatus::TOO_MANY_BLOBS:
                report.status = CameraStatus::BLOCKED;
                report.message = result.message;
                break;
            case detection::DetectionStatus::BAD_IMAGE:
            case detection::DetectionStatus::BAD_PARAMS:
                report.status = CameraStatus::MISSING;
                report.message = result.message;
                break;
        }
    }
    // A camera that delivers a frame with nothing in it while another sees markers is blocked.
    if (seeing > 0) {
        for (auto& [name, report] : out.cameras) {
            if (report.status == CameraStatus::OK && report.detections.empty()) {
                report.status = CameraStatus::BLOCKED;
                report.message = "no markers visible while other cameras see them";
            }
        }
    }
}

PipelineFrame TrinocularPipeline::process(const FrameSet& frames) {
    PipelineFrame out;
    std::vector<const Image*> images;
    checkCameras(frames, out, images);
    detect(images, out);
    std::vector<std::vector<Eigen::Vector2d>> detections(rig_.cameras.size());
    std::vector<std::vector<double>> radii(rig_.cameras.size());
    std::vector<bool> active(rig_.cameras.size(), false);
    for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
        const CameraReport& report = out.cameras[rig_.cameras[c].name()];
        active[c] = report.status == CameraStatus::OK;
        if (active[c]) {
            detections[c] = report.detections;
            radii[c] = report.blob_radii;
        }
    }
    out.matches = matching::matchAndTriangulate(rig_, detections, active, settings_.matching);
    if (settings_.matching.drop_shared_blob_views)
        matching::dropSharedBlobViews(rig_, detections, radii, out.matches, settings_.matching);
    for (const auto& m : out.matches.points) {
        if (m.group < 0) out.points.push_back(m.point.point);
    }
    for (const auto& [name, report] : out.cameras) {
        out.frame.cameras[name] = report.status;
        if (report.status != CameraStatus::OK) out.messages.push_back(name + " camera " +
                                                                       std::string(toString(report.status)) + ": " +
                                                                       report.message);
    }
    identify(out);
    return out;
}

void TrinocularPipeline::identify(PipelineFrame& out) {
    std::vector<tool_identification::MeasuredPoint> points;
    for (std::size_t i = 0; i < out.matches.points.size(); ++i) {
        const auto& m = out.matches.points[i];
        tool_identification::MeasuredPoint p;
        p.index = static_cast<int>(i);
        p.position = m.point.point;
        p.covariance = m.point.covariance;
        // A key per image detection: pair hypotheses sharing a blob exclude each other.
        for (std::size_t c = 0; c < m.detection.size(); ++c) {
            if (m.detection[c] < 0) continue;
            p.cameras.push_back(rig_.cameras[c].name());
            p.exclusive_keys.push_back(static_cast<int>(c) * 1'000'000 + m.detection[c]);
        }
        points.push_back(std::move(p));
    }
    tool_identification::IdentificationOptions options;
    options.min_tolerance_mm = settings_.identification_tolerance_mm * 0.25;
    const auto result = tool_identification::identifyTools(tools_, points, options);
    if (!result.message.empty()) out.messages.push_back(result.message);
    const std::size_t configured = rig_.cameras.size();
    for (const auto& t : result.tools) {
        ToolPose pose = tool_identification::toToolPose(t);
        if (isUsable(pose.status) && pose.cameras_used.size() < configured) pose.status = ToolStatus::DEGRADED;
        if (pose.pose && isUsable(pose.status)) {
            last_poses_[t.name] = pose.pose->matrix();
        } else {
            last_poses_.erase(t.name);
        }
        if (!t.message.empty() && pose.status != ToolStatus::OK) out.messages.push_back(t.name + ": " + t.message);
        out.frame.tools.push_back(std::move(pose));
    }
}

}  // namespace trident::tracking
