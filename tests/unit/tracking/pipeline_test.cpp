// The tracking pipeline on rendered frames against their ground truth, and every bad-input case.
#include <gtest/gtest.h>

#include "trident/image_simulation/scene.hpp"
#include "trident/tracking/pipeline.hpp"

using namespace trident;
using namespace trident::image_simulation;
using trident::tracking::TrinocularPipeline;

namespace {

struct Fixture {
    Scene scene = defaultScene(3, 7);
    ImageSimulator sim{scene.rig, scene.image};
    RenderedTriplet render(std::uint64_t i, const Faults& f = {}) const { return sim.render(scene.placed(i), i, f); }
};

const ToolPose& tool(const tracking::PipelineFrame& f, const std::string& name) {
    for (const auto& t : f.frame.tools) {
        if (t.name == name) return t;
    }
    throw std::runtime_error("no tool " + name);
}

void expectPoseNear(const ToolPose& t, const Eigen::Isometry3d& truth, double mm) {
    ASSERT_TRUE(t.pose.has_value()) << t.name;
    EXPECT_LT((t.pose->translation() - truth.translation()).norm(), mm) << t.name;
    const double angle = Eigen::AngleAxisd(t.pose->rotation().transpose() * truth.linear()).angle();
    EXPECT_LT(angle, 1e-3) << t.name;
}

bool anyOk(const tracking::PipelineFrame& f) {
    for (const auto& t : f.frame.tools) {
        if (t.status == ToolStatus::OK) return true;
    }
    return false;
}

}  // namespace

TEST(Pipeline, TracksBothToolsOnRenderedFrames) {
    Fixture fx;
    TrinocularPipeline p(fx.scene.rig, fx.scene.tools);
    for (std::uint64_t i = 0; i < 10; ++i) {
        const auto r = fx.render(i);
        const auto out = p.process(r.frames);
        for (const auto& [name, cam] : out.cameras) EXPECT_EQ(cam.status, CameraStatus::OK) << name;
        EXPECT_EQ(out.points.size(), 7u);  // the 3 spurious blobs per camera do not match
        for (const auto& name : {"handpiece", "reference"}) {
            const auto& t = tool(out, name);
            EXPECT_EQ(t.status, ToolStatus::OK) << name;
            expectPoseNear(t, r.truth.tool_poses.at(name), 0.05);
            EXPECT_EQ(t.cameras_used.size(), 3u);
            ASSERT_TRUE(t.fre_mm.has_value());
            EXPECT_LT(*t.fre_mm, 0.05);
        }
    }
}

TEST(Pipeline, RoiModeGivesTheFullScanPoses) {
    Fixture fx;
    tracking::PipelineSettings roi;
    roi.roi_mode = true;
    TrinocularPipeline full(fx.scene.rig, fx.scene.tools), tracked(fx.scene.rig, fx.scene.tools, roi);
    for (std::uint64_t i = 0; i < 8; ++i) {
        const auto r = fx.render(i);
        const auto a = full.process(r.frames), b = tracked.process(r.frames);
        if (i > 0) {
            for (const auto& [name, cam] : b.cameras) EXPECT_FALSE(cam.full_scan) << "frame " << i << " " << name;
        }
        for (const auto& name : {"handpiece", "reference"}) {
            ASSERT_TRUE(tool(a, name).pose && tool(b, name).pose);
            // The ROI threshold comes from the windows' borders, not the whole frame: centroids move
            // by a few 1e-4 px, far below the 0.005 px noise.
            EXPECT_LT((tool(a, name).pose->translation() - tool(b, name).pose->translation()).norm(), 1e-3);
        }
    }
}

TEST(Pipeline, AMissingCameraDegradesTracking) {
    Fixture fx;
    TrinocularPipeline p(fx.scene.rig, fx.scene.tools);
    Faults f;
    f.missing_cameras = {"right"};
    const auto r = fx.render(2, f);
    const auto out = p.process(r.frames);
    EXPECT_EQ(out.cameras.at("right").status, CameraStatus::MISSING);
    const auto& hp = tool(out, "handpiece");
    EXPECT_EQ(hp.status, ToolStatus::DEGRADED);
    expectPoseNear(hp, r.truth.tool_poses.at("handpiece"), 0.1);
    EXPECT_FALSE(anyOk(out));
}

TEST(Pipeline, ABlockedCameraIsReportedAndTheOthersTrack) {
    // The reference's markers 0 and 1 share an epipolar plane of the collinear rig: with one camera
    // blocked their pair hypotheses are ambiguous, and identification must still resolve them.
    Fixture fx;
    TrinocularPipeline p(fx.scene.rig, fx.scene.tools);
    for (const auto* cam : {"left", "middle", "right"}) {
        Faults f;
        f.blocked_cameras = {cam};
        for (std::uint64_t i = 0; i < 5; ++i) {
            const auto r = fx.render(3 + 7 * i, f);
            const auto out = p.process(r.frames);
            EXPECT_EQ(out.cameras.at(cam).status, CameraStatus::BLOCKED);
            EXPECT_EQ(out.frame.cameras.at(cam), CameraStatus::BLOCKED);
            for (const auto* name : {"handpiece", "reference"}) {
                EXPECT_EQ(tool(out, name).status, ToolStatus::DEGRADED) << cam << " blocked, " << name;
                expectPoseNear(tool(out, name), r.truth.tool_poses.at(name), 0.1);
            }
            EXPECT_FALSE(anyOk(out));
        }
    }
}

TEST(Pipeline, DesynchronisedCameraIsExcluded) {
    Fixture fx;
    TrinocularPipeline p(fx.scene.rig, fx.scene.tools);
    Faults trig;
    trig.trigger_offset["middle"] = 2;
    auto out = p.process(fx.render(4, trig).frames);
    EXPECT_EQ(out.cameras.at("middle").status, CameraStatus::DESYNC);
    EXPECT_EQ(tool(out, "handpiece").status, ToolStatus::DEGRADED);
    Faults late;
    late.timestamp_offset_ms["left"] = 15.0;
    out = p.process(fx.render(5, late).frames);
    EXPECT_EQ(out.cameras.at("left").status, CameraStatus::DESYNC);
    EXPECT_EQ(out.cameras.at("left").message, "timestamp +15.00 ms from the others");
}

TEST(Pipeline, BadImagesGiveCameraStatusNeverAPose) {
    Fixture fx;
    TrinocularPipeline p(fx.scene.rig, fx.scene.tools);
    auto frames = fx.render(1).frames;
    // Wrong size, sunlight, empty.
    frames.cameras.at("left").image->width = 1024;
    auto& mid = *frames.cameras.at("middle").image;
    std::fill(mid.bytes.begin(), mid.bytes.end(), std::uint8_t{255});
    frames.cameras.at("right").image->bytes.clear();
    const auto out = p.process(frames);
    EXPECT_EQ(out.cameras.at("left").status, CameraStatus::MISSING);
    EXPECT_NE(out.cameras.at("left").message.find("the calibration expects 2048x1088"), std::string::npos);
    EXPECT_EQ(out.cameras.at("middle").status, CameraStatus::BLOCKED);
    EXPECT_NE(out.cameras.at("right").status, CameraStatus::OK);
    for (const auto& t : out.frame.tools) EXPECT_FALSE(isUsable(t.status)) << t.name;
    EXPECT_FALSE(out.messages.empty());
}

TEST(Pipeline, DarkFramesAndDrapesAreHandled) {
    Fixture fx;
    TrinocularPipeline p(fx.scene.rig, fx.scene.tools);
    const auto dark = p.process(fx.sim.render({}, 0).frames);
    for (const auto& [name, cam] : dark.cameras) EXPECT_EQ(cam.status, CameraStatus::OK) << name;
    for (const auto& t : dark.frame.tools) EXPECT_EQ(t.status, ToolStatus::MISSING);

    Scene drape = defaultScene(400, 3);  // a reflective drape: hundreds of blobs
    const ImageSimulator sim(drape.rig, drape.image);
    const auto out = p.process(sim.render(drape.placed(0), 0).frames);
    for (const auto& [name, cam] : out.cameras) EXPECT_EQ(cam.status, CameraStatus::BLOCKED) << name;
    EXPECT_FALSE(anyOk(out));
}

TEST(Pipeline, RefusesToolSetsItCannotTellApart) {
    Fixture fx;
    ToolDefinition iso;
    iso.name = "isosceles";
    iso.markers = {{0, 0, 0}, {60, 0, 0}, {30, 50, 0}};
    EXPECT_THROW(TrinocularPipeline(fx.scene.rig, {iso}), ConfigError);
}

TEST(Pipeline, RoiModeScansInFullForAToolThatIsNotTracked) {
    // The reference appears only from frame 3 on: ROI windows around the handpiece alone would never
    // find it.
    Fixture fx;
    tracking::PipelineSettings roi;
    roi.roi_mode = true;
    TrinocularPipeline p(fx.scene.rig, fx.scene.tools, roi);
    for (std::uint64_t i = 0; i < 6; ++i) {
        Faults f;
        if (i < 3) {
            for (int m = 0; m < 4; ++m) f.hidden_markers.insert({"reference", m});
        }
        const auto out = p.process(fx.render(i, f).frames);
        EXPECT_EQ(tool(out, "reference").status, i < 3 ? ToolStatus::MISSING : ToolStatus::OK) << "frame " << i;
        EXPECT_EQ(tool(out, "handpiece").status, ToolStatus::OK) << "frame " << i;
    }
}
