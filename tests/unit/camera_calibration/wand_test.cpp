// LED-wand calibration against the simulator's truth: rendered wand frames (the tracker's LED renderer)
// and analytic detections, the wand file, the LED search, and the refusals.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "sim_helpers.hpp"
#include "trident/camera_calibration/wand.hpp"
#include "trident/image_simulation/image_simulator.hpp"
#include "trident/image_simulation/wand_renderer.hpp"

namespace cc = trident::camera_calibration;
namespace image_simulation = trident::image_simulation;
using cc::test::angleDeg;

namespace {

std::map<std::string, trident::camera::Intrinsics> trueIntrinsics(const trident::camera::CameraRig& rig) {
    std::map<std::string, trident::camera::Intrinsics> m;
    for (const auto& c : rig.cameras) m[c.name()] = c.intrinsics();
    return m;
}

// The LEDs of each pose projected through each camera, with Gaussian pixel noise.
std::vector<cc::WandDetection> analyticDetections(const trident::camera::CameraRig& rig, const cc::WandSpec& spec,
                                                  const std::vector<Eigen::Isometry3d>& poses, double noise_px,
                                                  std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, noise_px);
    std::vector<cc::WandDetection> out;
    for (std::size_t f = 0; f < poses.size(); ++f) {
        for (const auto& cam : rig.cameras) {
            cc::WandDetection d;
            d.camera = cam.name();
            d.frame = static_cast<int>(f);
            for (std::size_t l = 0; l < 3; ++l)
                d.pixels[l] = cam.project(poses[f] * Eigen::Vector3d(spec.leds_mm[l], 0, 0)) +
                              Eigen::Vector2d(n(rng), n(rng));
            out.push_back(d);
        }
    }
    return out;
}

struct ExtrinsicErrors {
    double rotation_deg = 0, centre_mm = 0;
};

ExtrinsicErrors compare(const trident::camera::CameraRig& truth, const trident::camera::CameraRig& got) {
    ExtrinsicErrors e;
    for (const auto& t : truth.cameras) {
        const auto& c = got.at(t.name());
        e.rotation_deg = std::max(e.rotation_deg, angleDeg(t.R(), c.R()));
        e.centre_mm = std::max(e.centre_mm, (t.center() - c.center()).norm());
    }
    return e;
}

}  // namespace

TEST(WandSpec, ReadsAndRefusesWithTheField) {
    const auto dir = std::filesystem::temp_directory_path() / ("trident_wand_spec_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const cc::WandSpec spec;
    cc::saveWandSpec(spec, dir / "wand.json");
    const auto back = cc::loadWandSpec(dir / "wand.json");
    EXPECT_EQ(back.leds_mm, spec.leds_mm);
    EXPECT_DOUBLE_EQ(back.lengthMm(), 250.0);
    const auto expectError = [&](const std::string& text, const std::string& needle) {
        std::ofstream(dir / "bad.json") << text;
        try {
            cc::loadWandSpec(dir / "bad.json");
            ADD_FAILURE() << "accepted " << text;
        } catch (const trident::ConfigError& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    expectError(R"({"leds_mm": [0, 125, 250]})", "spacings must differ");
    expectError(R"({"leds_mm": [0, 250]})", "leds_mm");
    expectError(R"({"leds_mm": [0, 300, 250]})", "leds_mm/2");
    expectError(R"({"leds_mm": [0, 90, 250], "colour": 1})", "colour");
    expectError(R"({"kind": "board", "leds_mm": [0, 90, 250]})", "kind");
    std::filesystem::remove_all(dir);
}

TEST(WandSearch, LabelsTheLedsAndIgnoresStrayBlobs) {
    const auto in = trident::camera::simulatedIntrinsics({});
    const cc::WandSpec spec;  // 0, 90, 250: LED 0 is next to the middle LED
    const Eigen::Vector2d a(500, 400), dir = Eigen::Vector2d(0.8, 0.6);
    const std::vector<Eigen::Vector2d> leds = {a, a + 90 * dir, a + 250 * dir};
    for (const auto& blobs : {std::vector<Eigen::Vector2d>{leds[2], leds[0], leds[1]},
                              std::vector<Eigen::Vector2d>{leds[1], {1500, 100}, leds[2], leds[0]}}) {
        const auto s = cc::findWand(blobs, in, spec);
        ASSERT_TRUE(s.detection) << s.reason;
        for (std::size_t l = 0; l < 3; ++l) EXPECT_LT((s.detection->pixels[l] - leds[l]).norm(), 1e-9) << l;
    }
    EXPECT_NE(cc::findWand({leds[0], leds[1]}, in, spec).reason.find("2 blobs"), std::string::npos);
    EXPECT_NE(cc::findWand({leds[0], leds[1] + Eigen::Vector2d(0, 40), leds[2]}, in, spec).reason.find("collinear"),
              std::string::npos);
    // Equal spacings in the image: the ends cannot be told apart.
    EXPECT_NE(cc::findWand({a, a + 125 * dir, a + 250 * dir}, in, spec).reason.find("foreshortened"),
              std::string::npos);
}

// Rendered frames: the tracker's LED renderer (blur 0.7 px, read noise 2 DN, 8-bit), core/optical/detection,
// true intrinsics (as from a prior board calibration). The bright 3 mm LEDs give centroids good to
// ~0.006 px RMS (the BA residual), so with 40 frames the poses come out to ~0.0002 deg and ~0.002 mm
// (seed 7) and the free wand length to ~0.003 mm std. The limits (0.002 deg, 0.03 mm, length worst
// 0.05 mm) are about 10x those, room for other seeds without hiding a real regression.
TEST(WandCalibration, RenderedFramesRecoverTheTruth) {
    const auto rig = trident::camera::makeSimulatedRig({});
    const cc::WandSpec spec;
    const int n = 40;
    const auto poses = image_simulation::wandPosesForCalibration(rig, spec.leds_mm, n, 7);
    image_simulation::ImageSimulatorSettings settings;
    settings.seed = 7;
    const image_simulation::ImageSimulator simulator(rig, settings);
    const auto tool = image_simulation::wandTool(spec.leds_mm);
    const auto read = [&](std::size_t v) {
        const auto r = simulator.render({{tool, poses[v]}}, v);
        std::map<std::string, trident::Image> images;
        for (const auto& [cam, frame] : r.frames.cameras) images[cam] = *frame.image;
        return images;
    };
    int progress_calls = 0;
    const auto cal = cc::calibrateRigWand(n, read, spec, trueIntrinsics(rig), {},
                                          [&](const std::string&, int, int) { ++progress_calls; });
    const auto& r = cal.report;
    const auto e = compare(rig, cal.rig);
    std::printf("rendered wand, %d frames: used %d, BA RMS %.4f px (left %.4f, middle %.4f, right %.4f), "
                "rotation error %.4f deg, centre error %.3f mm, wand length error mean %.4f std %.4f worst %.4f mm\n",
                n, r.frames_used, r.ba_rms_px, r.camera_rms_px.at("left"), r.camera_rms_px.at("middle"),
                r.camera_rms_px.at("right"), e.rotation_deg, e.centre_mm, r.length_error_mean_mm,
                r.length_error_std_mm, r.length_error_worst_mm);
    EXPECT_GT(progress_calls, n);
    EXPECT_GE(r.frames_used, n - 2);
    EXPECT_LT(r.ba_rms_px, 0.1);
    EXPECT_LT(e.rotation_deg, 0.002);
    EXPECT_LT(e.centre_mm, 0.03);
    EXPECT_LT(std::abs(r.length_error_mean_mm), 0.01);
    EXPECT_LT(r.length_error_worst_mm, 0.05);
    EXPECT_GT(r.image_coverage.at("middle"), 0.5);
    EXPECT_LT(cal.rig.at("middle").center().norm(), 1e-12);
}

// Nominal intrinsics (f = 2909 px, centred principal point, no distortion) refined in the bundle
// adjustment, on analytic detections with 0.05 px noise (8x the rendered centroid noise): the
// self-calibration is weaker than with known intrinsics (focal length, principal point and rotation
// trade). Measured 0.011 deg, 0.11 mm, fx 0.02 %; limits 0.05 deg, 0.5 mm, 0.1 %.
TEST(WandCalibration, NominalIntrinsicsRefined) {
    const auto rig = trident::camera::makeSimulatedRig({});
    const cc::WandSpec spec;
    const int n = 80;
    const auto poses = image_simulation::wandPosesForCalibration(rig, spec.leds_mm, n, 11);
    const auto dets = analyticDetections(rig, spec, poses, 0.05, 3);
    std::map<std::string, trident::camera::Intrinsics> nominal;
    for (const auto& c : rig.cameras) nominal[c.name()] = cc::nominalIntrinsics(2048, 1088, 2909.0);
    cc::WandCalibrationOptions opt;
    opt.refine_intrinsics = true;
    const auto cal = cc::calibrateRigWandFromDetections(dets, n, spec, nominal, opt);
    const auto e = compare(rig, cal.rig);
    double fx = 0;
    for (const auto& t : rig.cameras) fx = std::max(fx, std::abs(cal.rig.at(t.name()).K()(0, 0) / t.K()(0, 0) - 1));
    std::printf("nominal intrinsics refined, %d frames: BA RMS %.4f px, rotation %.4f deg, centre %.3f mm, "
                "fx %.4f %%, wand length worst %.4f mm\n",
                n, cal.report.ba_rms_px, e.rotation_deg, e.centre_mm, 100 * fx, cal.report.length_error_worst_mm);
    EXPECT_LT(cal.report.ba_rms_px, 0.1);
    EXPECT_LT(e.rotation_deg, 0.05);
    EXPECT_LT(e.centre_mm, 0.5);
    EXPECT_LT(fx, 0.001);
    EXPECT_TRUE(cal.report.intrinsics_refined);
}

TEST(WandCalibration, RefusesTooFewFrames) {
    const auto rig = trident::camera::makeSimulatedRig({});
    const cc::WandSpec spec;
    const auto poses = image_simulation::wandPosesForCalibration(rig, spec.leds_mm, 10, 2);
    try {
        cc::calibrateRigWandFromDetections(analyticDetections(rig, spec, poses, 0.05, 1), 10, spec,
                                           trueIntrinsics(rig));
        FAIL() << "10 frames accepted";
    } catch (const cc::CalibrationRefused& e) {
        EXPECT_NE(std::string(e.what()).find("10 usable frames"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("at least 20"), std::string::npos) << e.what();
    }
}

TEST(WandCalibration, RefusesPoorCoverage) {
    const auto rig = trident::camera::makeSimulatedRig({});
    const cc::WandSpec spec;
    // 30 frames, all near the centre of the field of view at 880-920 mm: a small patch of each image.
    image_simulation::WandSpreadSpec narrow;
    narrow.depth_min_mm = 880;
    narrow.depth_max_mm = 920;
    narrow.max_out_of_plane_deg = 10;
    auto poses = image_simulation::wandPosesForCalibration(rig, spec.leds_mm, 30, 4, narrow);
    // All frames the same way round near the centre: the LEDs cover a thin band of each image.
    for (auto& p : poses) {
        const Eigen::Vector3d jitter = 0.02 * (p.translation() - Eigen::Vector3d(0, 0, p.translation().z()));
        p.linear() = poses.front().linear();
        p.translation() = Eigen::Vector3d(0, 0, 900) - p.linear() * Eigen::Vector3d(125, 0, 0) + jitter;
    }
    try {
        cc::calibrateRigWandFromDetections(analyticDetections(rig, spec, poses, 0.05, 1), 30, spec,
                                           trueIntrinsics(rig));
        FAIL() << "poor coverage accepted";
    } catch (const cc::CalibrationRefused& e) {
        EXPECT_NE(std::string(e.what()).find("of the image"), std::string::npos) << e.what();
    }
    // Good image coverage but a thin slab of depth: refused for the working volume.
    narrow.max_out_of_plane_deg = 0;
    narrow.depth_min_mm = 1100;
    narrow.depth_max_mm = 1150;
    const auto slab = image_simulation::wandPosesForCalibration(rig, spec.leds_mm, 40, 5, narrow);
    try {
        cc::calibrateRigWandFromDetections(analyticDetections(rig, spec, slab, 0.05, 1), 40, spec,
                                           trueIntrinsics(rig));
        FAIL() << "thin depth slab accepted";
    } catch (const cc::CalibrationRefused& e) {
        EXPECT_NE(std::string(e.what()).find("working depth"), std::string::npos) << e.what();
    }
}
