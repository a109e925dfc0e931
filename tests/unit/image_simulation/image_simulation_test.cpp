// The rendered frames against their own ground truth, and the frame folder round trip.
#include <gtest/gtest.h>

#include <numeric>

#include "../config_error.hpp"
#include "../test_files.hpp"
#include "trident/camera/calibration_file.hpp"
#include "trident/camera/simulated_rig.hpp"
#include "trident/config/tool_file.hpp"
#include "trident/detection/detector.hpp"
#include "trident/frame_io/frame_folder.hpp"
#include "trident/image_simulation/image_simulator.hpp"
#include "trident/image_simulation/scene.hpp"

using namespace trident;
using namespace trident::image_simulation;

namespace {

ToolDefinition handpiece() {
    ToolDefinition t;
    t.name = "handpiece";
    t.markers = {{-40, 0, 0}, {35, 0, 0}, {0, 55, 0}};
    t.tip = Eigen::Vector3d(0, -25, -140);
    return t;
}

PlacedTool placed(const Eigen::Vector3d& at) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = at;
    return {handpiece(), pose};
}

// Intensity-weighted centroid of the bright pixels in a window (background subtracted).
Eigen::Vector2d centroid(const Image& img, const Eigen::Vector2d& around, int half, double bg) {
    double sx = 0, sy = 0, s = 0;
    for (int y = static_cast<int>(around.y()) - half; y <= static_cast<int>(around.y()) + half; ++y) {
        for (int x = static_cast<int>(around.x()) - half; x <= static_cast<int>(around.x()) + half; ++x) {
            const double v = img.bytes[static_cast<std::size_t>(y) * img.width + x] - bg;
            if (v < 20) continue;
            sx += v * x;
            sy += v * y;
            s += v;
        }
    }
    return {sx / s, sy / s};
}

}  // namespace

TEST(ImageSimulator, LedsAppearAtTheirTrueProjections) {
    const ImageSimulator sim(camera::makeSimulatedRig({}), {});
    const auto out = sim.render({placed({10, -20, 900})}, 0);
    ASSERT_EQ(out.frames.cameras.size(), 3u);
    ASSERT_EQ(out.truth.markers.size(), 3u);
    for (const auto& m : out.truth.markers) {
        for (const auto& cam : {"left", "middle", "right"}) {
            ASSERT_TRUE(m.visible.at(cam));
            const Image& img = *out.frames.cameras.at(cam).image;
            EXPECT_EQ(img.width, 2048);
            EXPECT_EQ(img.height, 1088);
            const Eigen::Vector2d c = centroid(img, m.pixel.at(cam), 10, 10.0);
            EXPECT_LT((c - m.pixel.at(cam)).norm(), 0.15) << cam << " marker " << m.index;
        }
    }
}

// Two LEDs side by side at 900 mm, from touching to well apart: where the signal between their discs
// stays above the detector's contrast (plus a noise margin) they are one blob; where it stays below
// (less the margin) the detector resolves both, each at its own true projection.
TEST(ImageSimulator, BridgeSignalTellsWhenTwoLedsAreOneBlob) {
    const auto rig = camera::makeSimulatedRig({});
    const ImageSimulator sim(rig, {});
    const auto& cam = *rig.find("middle");
    const detection::DetectionParams params;
    const double noise = sim.settings().sensor.read_noise_dn;
    const double contrast = std::max(params.auto_k * noise, params.auto_min_contrast);
    const Eigen::Vector3d at(5, -10, 900);
    EXPECT_NEAR(sim.bridgeSignalDn(cam, at, at), 2.0 * sim.settings().led.peak_dn, 1.0);  // two full discs
    EXPECT_LT(sim.bridgeSignalDn(cam, at, at + Eigen::Vector3d(20, 0, 0)), 1e-6);
    int joined = 0, resolved = 0;
    for (double gap_mm = 2.4; gap_mm <= 4.6; gap_mm += 0.05) {
        ToolDefinition pair;
        pair.name = "pair";
        pair.markers = {{0, 0, 0}, {gap_mm, 0, 0}};
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.translation() = at;
        const auto out = sim.render({{pair, pose}}, static_cast<std::uint64_t>(gap_mm * 100));
        const double bridge = sim.bridgeSignalDn(cam, out.truth.markers[0].world, out.truth.markers[1].world);
        const auto found = detection::detect(*out.frames.cameras.at("middle").image, params);
        int near_truth = 0;
        for (const auto& m : out.truth.markers) {
            for (const auto& blob : found.blobs) near_truth += (blob.centre - m.pixel.at("middle")).norm() < 0.1;
        }
        if (bridge > contrast + 3.0 * noise) {
            ++joined;
            EXPECT_LT(near_truth, 2) << "gap " << gap_mm << " mm, bridge " << bridge << " DN";
        } else if (bridge < contrast - 3.0 * noise) {
            ++resolved;
            EXPECT_EQ(near_truth, 2) << "gap " << gap_mm << " mm, bridge " << bridge << " DN";
        }
    }
    EXPECT_GT(joined, 3);
    EXPECT_GT(resolved, 3);
}

TEST(ImageSimulator, BackgroundHasTheConfiguredLevelAndNoise) {
    ImageSimulatorSettings s;
    s.sensor.background_dn = 12.0;
    s.sensor.read_noise_dn = 2.0;
    const ImageSimulator sim(camera::makeSimulatedRig({}), s);
    const auto out = sim.render({}, 3);
    const auto& b = out.frames.cameras.at("middle").image->bytes;
    const double mean = std::accumulate(b.begin(), b.end(), 0.0) / b.size();
    double var = 0;
    for (auto v : b) var += (v - mean) * (v - mean);
    EXPECT_NEAR(mean, 12.0, 0.05);
    EXPECT_NEAR(std::sqrt(var / b.size()), std::sqrt(4.0 + 1.0 / 12.0), 0.05);  // read noise + quantisation
}

TEST(ImageSimulator, DeterministicWithASeedAndDifferentPerFrame) {
    const ImageSimulator a(camera::makeSimulatedRig({}), {}), b(camera::makeSimulatedRig({}), {});
    const auto fa = a.render({placed({0, 0, 800})}, 5), fb = b.render({placed({0, 0, 800})}, 5);
    EXPECT_EQ(fa.frames.cameras.at("left").image->bytes, fb.frames.cameras.at("left").image->bytes);
    const auto next = a.render({placed({0, 0, 800})}, 6);
    EXPECT_NE(fa.frames.cameras.at("left").image->bytes, next.frames.cameras.at("left").image->bytes);
}

TEST(ImageSimulator, FaultsHideWhatTheyShould) {
    const ImageSimulator sim(camera::makeSimulatedRig({}), {});
    Faults f;
    f.blocked_cameras = {"right"};
    f.missing_cameras = {"left"};
    f.hidden_markers = {{"handpiece", 2}};
    f.trigger_offset["middle"] = 1;
    const auto out = sim.render({placed({0, 0, 900})}, 10, f);
    EXPECT_EQ(out.frames.cameras.at("left").status, CameraStatus::MISSING);
    EXPECT_FALSE(out.frames.cameras.at("left").image.has_value());
    EXPECT_EQ(out.frames.cameras.at("middle").trigger_index, 11u);
    const auto& right = out.frames.cameras.at("right").image->bytes;
    EXPECT_LT(*std::max_element(right.begin(), right.end()), 40);  // nothing bright behind the block
    for (const auto& m : out.truth.markers) {
        EXPECT_FALSE(m.visible.at("right"));
        EXPECT_EQ(m.visible.at("middle"), m.index != 2);
    }
}

TEST(ImageSimulator, SpuriousReflectionsAreRenderedAndReported) {
    ImageSimulatorSettings s;
    s.spurious.count = 3;
    const ImageSimulator sim(camera::makeSimulatedRig({}), s);
    const auto out = sim.render({}, 0);
    EXPECT_EQ(out.truth.spurious.size(), 9u);
    for (const auto& sp : out.truth.spurious) {
        const Image& img = *out.frames.cameras.at(sp.camera).image;
        const int x = static_cast<int>(std::lround(sp.pixel.x())), y = static_cast<int>(std::lround(sp.pixel.y()));
        EXPECT_GT(img.bytes[static_cast<std::size_t>(y) * img.width + x], 40);
    }
    EXPECT_NE(truthToJson(out.truth).find("\"spurious\": [{\"camera\""), std::string::npos);
}

TEST(FrameFolder, TripletsRoundTripAndMissingFilesAreMissingCameras) {
    test::TempDir dir;
    ImageSimulatorSettings s;
    s.sensor.sixteen_bit = true;
    const ImageSimulator sim(camera::makeSimulatedRig({}), s);
    auto out = sim.render({placed({0, 0, 900})}, 42);
    out.frames.cameras.at("right").image.reset();  // right camera gave no frame
    frame_io::writeTriplet(dir.path(), out.frames);
    EXPECT_EQ(frame_io::listFrameIndices(dir.path()), std::vector<std::uint64_t>{42});
    const auto back = frame_io::readTriplet(dir.path(), 42, {"left", "middle", "right"}, {{"left", {2048, 1088}}});
    EXPECT_EQ(back.cameras.at("left").status, CameraStatus::OK);
    EXPECT_EQ(back.cameras.at("left").image->format, PixelFormat::Mono16);
    EXPECT_EQ(back.cameras.at("left").image->bytes, out.frames.cameras.at("left").image->bytes);
    EXPECT_EQ(back.cameras.at("right").status, CameraStatus::MISSING);
    EXPECT_NE(back.cameras.at("right").error.find("000042_right.png: no frame"), std::string::npos);
}

TEST(FrameFolder, BadFilesAreClearErrorsNotCrashes) {
    test::TempDir dir;
    dir.write("000001_left.png", "not a png at all");
    const auto set = frame_io::readTriplet(dir.path(), 1, {"left"});
    EXPECT_EQ(set.cameras.at("left").status, CameraStatus::MISSING);
    EXPECT_NE(set.cameras.at("left").error.find("000001_left.png: unreadable image"), std::string::npos)
        << set.cameras.at("left").error;
    Image small;
    small.width = 64;
    small.height = 32;
    small.bytes.assign(64 * 32, 7);
    frame_io::writeImage(dir.path() / "000002_left.png", small);
    const auto wrong = frame_io::readTriplet(dir.path(), 2, {"left"}, {{"left", {2048, 1088}}});
    EXPECT_EQ(wrong.cameras.at("left").status, CameraStatus::MISSING);
    EXPECT_NE(wrong.cameras.at("left").error.find("image is 64x32, the calibration expects 2048x1088"),
              std::string::npos);
    EXPECT_THROW(frame_io::listFrameIndices(dir.path() / "absent"), ConfigError);
}

TEST(FrameFolder, TimingKeepsEachCamerasTriggerIndexAndTimestamp) {
    test::TempDir dir;
    const ImageSimulator sim(camera::makeSimulatedRig({}), {});
    Faults f;
    f.trigger_offset["right"] = 1;
    f.timestamp_offset_ms["left"] = 5.0;
    for (std::uint64_t i = 7; i < 9; ++i) frame_io::writeTriplet(dir.path(), sim.render({placed({0, 0, 900})}, i, f).frames);
    const auto timing = frame_io::loadTiming(dir.path());
    ASSERT_TRUE(timing.has_value());
    EXPECT_EQ(timing->size(), 6u);
    const auto written = sim.render({}, 8, f).frames;
    const auto back = frame_io::readTriplet(dir.path(), 8, {"left", "middle", "right"}, {}, timing);
    for (const auto& cam : {"left", "middle", "right"}) {
        const auto& want = written.cameras.at(cam);
        const auto& got = back.cameras.at(cam);
        ASSERT_EQ(got.status, CameraStatus::OK) << cam;
        EXPECT_EQ(got.trigger_index, want.trigger_index) << cam;
        const std::chrono::duration<double, std::micro> off = got.timestamp.time - want.timestamp.time;
        EXPECT_NEAR(off.count(), 0.0, 1.0) << cam;  // kept to the microsecond
    }
    EXPECT_EQ(back.cameras.at("right").trigger_index, 9u);
    // Without the timing file, every camera has the folder's index and one time.
    const auto plain = frame_io::readTriplet(dir.path(), 8, {"left", "right"});
    EXPECT_EQ(plain.cameras.at("right").trigger_index, 8u);
    EXPECT_EQ(plain.cameras.at("left").timestamp.time, plain.cameras.at("right").timestamp.time);
}

TEST(FrameFolder, AnImageWithoutATimingRowIsMissingAndBadRowsNameTheirLine) {
    test::TempDir dir;
    const ImageSimulator sim(camera::makeSimulatedRig({}), {});
    frame_io::writeTriplet(dir.path(), sim.render({}, 3).frames);
    dir.write("timing.csv", "frame,camera,trigger_index,timestamp_us\n3,left,3,1000\n3,middle,3,1000\n");
    const auto timing = frame_io::loadTiming(dir.path());
    const auto set = frame_io::readTriplet(dir.path(), 3, {"left", "middle", "right"}, {}, timing);
    EXPECT_EQ(set.cameras.at("middle").status, CameraStatus::OK);
    EXPECT_EQ(set.cameras.at("right").status, CameraStatus::MISSING);
    EXPECT_EQ(set.cameras.at("right").error, "000003_right.png: no row in timing.csv, its synchronisation is unknown");

    const auto file = (dir.path() / "timing.csv").string();
    const std::vector<std::pair<std::string, std::string>> bad = {
        {"3,left,3\n", file + ":1: expected 4 fields \"frame,camera,trigger_index,timestamp_us\", got 3"},
        {"x,left,3,0\n", file + ":1: frame: expected a whole number, got 'x'"},
        {"3,,3,0\n", file + ":1: camera: expected a camera name"},
        {"3,left,-1,0\n", file + ":1: trigger_index: expected a whole number, got '-1'"},
        {"3,left,3,1.5\n", file + ":1: timestamp_us: expected an integer, got '1.5'"},
        {"3,left,3,9999999999999999999\n", file + ":1: timestamp_us: expected an integer, got '9999999999999999999'"},
        {"3,left,3,0\n4,left,4,0\n3,left,3,9\n",
         file + ":3: frame 3, camera left is already on line 1 (two recordings in one folder?)"},
    };
    for (const auto& [text, message] : bad) {
        dir.write("timing.csv", text);
        EXPECT_EQ(test::errorOf([&] { frame_io::loadTiming(dir.path()); }), message) << text;
    }
}

TEST(Resources, ShippedToolsAndCalibrationAreTheSimulatorDefaults) {
    const std::filesystem::path res = std::filesystem::path(TRIDENT_SOURCE_DIR) / "resources";
    for (const auto& [file, want] : {std::pair{"handpiece_t.json", defaultHandpiece()},
                                     std::pair{"reference_jaw.json", defaultReference()}}) {
        const auto got = config::loadToolFile(res / "tools" / file);
        EXPECT_EQ(got.name, want.name);
        ASSERT_EQ(got.markers.size(), want.markers.size());
        for (std::size_t i = 0; i < got.markers.size(); ++i) EXPECT_EQ(got.markers[i], want.markers[i]) << file;
        EXPECT_EQ(got.tip.has_value(), want.tip.has_value());
        if (got.tip) {
            EXPECT_EQ(*got.tip, *want.tip);
        }
        if (got.axis) {
            EXPECT_LT((*got.axis - *want.axis).norm(), 1e-12);
        }
    }
    const auto rig = camera::loadCalibration(res / "calibration" / "simulated_rig.json");
    const auto truth = camera::makeSimulatedRig({});
    ASSERT_EQ(rig.cameras.size(), truth.cameras.size());
    for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
        EXPECT_EQ(rig.cameras[c].name(), truth.cameras[c].name());
        EXPECT_LT((rig.cameras[c].K() - truth.cameras[c].K()).norm(), 1e-9);
        EXPECT_LT((rig.cameras[c].R() - truth.cameras[c].R()).norm(), 1e-12);
        EXPECT_LT((rig.cameras[c].t() - truth.cameras[c].t()).norm(), 1e-9);
    }
}

TEST(Scene, FaultsFromJsonReachTheRenderer) {
    const config::Json j = config::Json::parse(R"({
      "spurious": {"count": 0},
      "faults": {"masks": [{"camera": "left", "x": 0, "y": 0, "width": 2048, "height": 1088, "level_dn": 30}],
                 "trigger_offset": {"right": 3}, "timestamp_offset_ms": {"middle": 4.5},
                 "hidden_markers": [{"tool": "reference", "marker": 1}]}})");
    const Scene scene = readScene(config::JsonReader(j, "scene.json"), ".");
    const ImageSimulator sim(scene.rig, scene.image);
    const auto out = sim.render(scene.placed(0), 0, scene.faults);
    EXPECT_EQ(out.frames.cameras.at("right").trigger_index, 3u);
    const auto skew = out.frames.cameras.at("middle").timestamp.time - out.frames.cameras.at("left").timestamp.time;
    const double skew_ms = std::chrono::duration<double, std::milli>(skew).count();
    EXPECT_NEAR(skew_ms, 4.5, 1e-6);
    for (const auto& m : out.truth.markers) {
        EXPECT_FALSE(m.visible.at("left"));  // behind the mask
        EXPECT_EQ(m.visible.at("middle"), !(m.tool == "reference" && m.index == 1));
    }
    const config::Json bad = config::Json::parse(R"({"faults": {"masks": [{"camera": "left", "widht": 3}]}})");
    EXPECT_THROW(readScene(config::JsonReader(bad, "scene.json"), "."), ConfigError);
}
