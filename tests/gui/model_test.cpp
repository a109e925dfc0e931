// The clinical app's model without Qt: the tracking thread over the simulator plugin, the QA driver, and
// a whole case from the CBCT to the deviation report, checked against the simulated truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include "../unit/test_files.hpp"
#include "gui_test_support.hpp"
#include "trident/deviation/deviation.hpp"
#include "trident/gui/case_model.hpp"
#include "trident/navigation/case_setup.hpp"
#include "trident/gui/live_touches.hpp"
#include "trident/gui/panoramic.hpp"
#include "trident/gui/qa_driver.hpp"
#include "trident/gui/tracking_service.hpp"
#include "trident/kernel/site_config.hpp"
#include "trident/instrument_calibration/instrument_file.hpp"
#include "trident/phantom/phantom.hpp"
#include "trident/phantom/trace.hpp"

using namespace trident;
using namespace trident::gui;
namespace fs = std::filesystem;

namespace {

using test::phantomDir;
using test::writePostopScan;
using test::qaSite;

fs::path workDir(const std::string& name) {
    const fs::path d = fs::path(TRIDENT_BINARY_DIR) / "tests" / "gui" / "work" / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// Waits until the tracker has delivered `n` more frames (the simulator runs in real time at 60 Hz).
void waitFrames(const TrackingService& t, std::uint64_t n) {
    const auto start = t.snapshot().frames;
    for (int i = 0; i < 2000 && t.snapshot().frames < start + n; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

const ToolDefinition& tool(const kernel::SiteConfig& site, const std::string& name) {
    for (const auto& t : site.tools) {
        if (t.name == name) return t;
    }
    throw std::runtime_error("no tool " + name);
}

}  // namespace

TEST(TrackingService, RunsTheSiteTrackerOnItsThreadAndReportsCamerasAndTools) {
    TrackingService tracking(qaSite());
    ASSERT_TRUE(tracking.start()) << tracking.lastError();
    waitFrames(tracking, 30);
    const auto s = tracking.snapshot();
    EXPECT_TRUE(s.running);
    EXPECT_GE(s.frames, 30u);
    EXPECT_DOUBLE_EQ(s.nominal_rate_hz, 60.0);
    ASSERT_EQ(s.cameras.size(), 3u);
    for (const auto& [name, status] : s.cameras) EXPECT_EQ(status, CameraStatus::OK) << name;
    ASSERT_EQ(s.tools.size(), 2u);
    EXPECT_EQ(s.tools[0].name, "handpiece");
    EXPECT_EQ(s.tools[0].status, ToolStatus::OK);
    EXPECT_TRUE(s.tools[0].pose.has_value());
    EXPECT_GE(s.last_frame_age_ms, 0.0);
}

TEST(TrackingService, ABlockedCameraIsReportedAndTheToolsAreDegraded) {
    auto site = qaSite();
    TrackingService tracking(site);
    auto qa = QaDriver::forSite(site, tracking.instrumentTool(), tracking.referenceTool());
    ASSERT_TRUE(qa.has_value());
    ASSERT_TRUE(tracking.start());
    qa->blockCamera("right", true);
    waitFrames(tracking, 10);
    auto s = tracking.snapshot();
    EXPECT_EQ(s.cameras.at("right"), CameraStatus::BLOCKED);
    EXPECT_EQ(s.tools[0].status, ToolStatus::DEGRADED);
    EXPECT_EQ(s.tools[0].cameras_used.size(), 2u);
    qa->blockCamera("right", false);
    waitFrames(tracking, 10);
    s = tracking.snapshot();
    EXPECT_EQ(s.cameras.at("right"), CameraStatus::OK);
    EXPECT_EQ(s.tools[0].status, ToolStatus::OK);
}

TEST(TrackingService, ADisconnectStopsTheThreadWithTheDevicesReasonAndARestartRecovers) {
    auto site = qaSite();
    TrackingService tracking(site);
    auto qa = QaDriver::forSite(site, tracking.instrumentTool(), tracking.referenceTool());
    ASSERT_TRUE(qa.has_value());
    ASSERT_TRUE(tracking.start());
    waitFrames(tracking, 10);
    qa->disconnectTracker(true);
    EXPECT_TRUE(qa->trackerDisconnected());
    for (int i = 0; i < 400 && tracking.running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_FALSE(tracking.running());
    EXPECT_NE(tracking.lastError().find("cable was pulled"), std::string::npos) << tracking.lastError();
    // At once, not only after the staleness limit: nothing live, no rate.
    const auto s = tracking.snapshot();
    EXPECT_DOUBLE_EQ(s.frame_rate_hz, 0.0);
    for (const auto& t : s.tools) {
        EXPECT_FALSE(t.pose.has_value()) << t.name;
        EXPECT_EQ(t.status, ToolStatus::STALE) << t.name;
        EXPECT_TRUE(t.cameras_used.empty()) << t.name;
    }
    bool alarm = false;
    for (const auto& e : tracking.eventsSince(0)) alarm = alarm || e.event.severity == kernel::Severity::Alarm;
    EXPECT_TRUE(alarm);
    qa->disconnectTracker(false);
    ASSERT_TRUE(tracking.start()) << tracking.lastError();
    waitFrames(tracking, 10);
    EXPECT_TRUE(tracking.running());
    EXPECT_EQ(tracking.snapshot().tools[0].status, ToolStatus::OK);
}

TEST(TrackingService, PosesKeepTheirFramesToTheDrillAndAWrongChainIsRefused) {
    auto site = qaSite();
    TrackingService tracking(site);
    auto qa = QaDriver::forSite(site, tracking.instrumentTool(), tracking.referenceTool());
    ASSERT_TRUE(qa.has_value());
    ASSERT_TRUE(tracking.start()) << tracking.lastError();
    const Eigen::Vector3d point(-10.0, 25.0, 5.0);  // image frame
    qa->touch(point);
    waitFrames(tracking, 30);
    const auto s = tracking.snapshot();
    const auto* hp = s.tool(tracking.instrumentTool());
    const auto* ref = s.tool(tracking.referenceTool());
    ASSERT_TRUE(hp && hp->pose && ref && ref->pose);
    // The poses as the tracker made them, frames and all.
    EXPECT_EQ(hp->pose->describe(), "handpiece->tracker");
    EXPECT_EQ(ref->pose->describe(), "reference->tracker");
    // The scene's truth as the registration; the drill's chain as the 3D view composes it.
    const RigidTransform reference_to_image(frames::kReference, frames::kImage, qa->imageToReference().inverse());
    const RigidTransform chain =
        navigation::instrumentToImage(reference_to_image, *ref->pose, *hp->pose, tracking.referenceTool());
    EXPECT_EQ(chain.describe(), "handpiece->image");
    InstrumentModel instrument;
    instrument.name = "qa";
    instrument.tool = "handpiece";
    instrument.tip_mm = qa->trueTip();
    instrument.axis = qa->trueAxis();
    instrument.drill_model_to_tool = RigidTransform(frames::kDrillModel, "handpiece");
    const FramedPoint tip = navigation::instrumentTip(chain, instrument);
    EXPECT_EQ(tip.frame, frames::kImage);
    EXPECT_LT((tip.p - point).norm(), 0.5);
    // A registration from the tracker, or the two poses swapped, is refused, never composed.
    EXPECT_THROW(navigation::instrumentToImage(RigidTransform(frames::kTracker, frames::kImage), *ref->pose, *hp->pose,
                                               tracking.referenceTool()),
                 FrameMismatchError);
    EXPECT_THROW(navigation::instrumentToImage(reference_to_image, *hp->pose, *ref->pose, tracking.referenceTool()),
                 FrameMismatchError);
    // The fiducial touches go through the same chain.
    tracking.startRecording();
    waitFrames(tracking, 10);
    const auto rec = tracking.stopRecording();
    ASSERT_FALSE(rec.instrument_in_reference.empty());
    EXPECT_EQ(rec.frame_mismatches, 0u);
    EXPECT_LT((reference_to_image.matrix() * rec.instrument_in_reference.back() * qa->trueTip() - point).norm(), 0.5);
    // Navigating with an instrument calibrated on another tool: INVALID with the reason, an alarm, no numbers,
    // and the engine goes on.
    InstrumentModel pointer = instrument;
    pointer.tool = "pointer";
    pointer.drill_model_to_tool = RigidTransform(frames::kDrillModel, "pointer");
    navigation::NavigatorOptions o;
    o.stale_after_ms = tracking.staleAfterMs();
    tracking.setNavigator(std::make_unique<navigation::Navigator>(pointer, reference_to_image,
                                                                  navigation::PlannedAxis{point, point + Eigen::Vector3d(0, 0, 8)},
                                                                  o, &tracking.session().events()));
    waitFrames(tracking, 10);
    const auto nav = tracking.snapshot();
    ASSERT_TRUE(nav.navigation.has_value());
    EXPECT_EQ(nav.navigation->state, navigation::GuidanceState::INVALID);
    EXPECT_FALSE(nav.navigation->guidance.has_value());
    EXPECT_NE(nav.navigation->reason.find("frame mismatch: "), std::string::npos) << nav.navigation->reason;
    bool alarm = false;
    for (const auto& e : tracking.eventsSince(0)) alarm = alarm || (e.event.type == "alarm" && e.event.source == "frame_mismatch");
    EXPECT_TRUE(alarm);
    EXPECT_TRUE(tracking.running());
    tracking.setNavigator(nullptr);
}

TEST(SiteGuiSettings, AreReadResolvedAndValidated) {
    const fs::path dir = workDir("site-gui");
    const auto load = [&](const std::string& gui) {
        std::ofstream(dir / "site.json") << R"({"site": "x", "gui": )" + gui + "}";
        return kernel::loadSiteConfig(dir / "site.json");
    };
    const auto none = kernel::loadSiteConfig(fs::path(TRIDENT_SOURCE_DIR) / "resources" / "sites" / "qa_gui.json");
    EXPECT_FALSE(none.gui.alarm_sound.has_value());
    auto site = load(R"({"alarm_sound": "sounds/alarm.wav", "alarm_volume": 0.5})");
    ASSERT_TRUE(site.gui.alarm_sound.has_value());
    EXPECT_EQ(fs::path(*site.gui.alarm_sound), (fs::absolute(dir) / "sounds" / "alarm.wav").lexically_normal());
    EXPECT_DOUBLE_EQ(site.gui.alarm_volume, 0.5);
    EXPECT_EQ(*load(R"({"alarm_sound": "tone"})").gui.alarm_sound, "tone");
    const auto error = [&](const std::string& gui) {
        try {
            load(gui);
        } catch (const ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(error(R"({"alarm_volume": 2})").find("alarm_volume"), std::string::npos) << error(R"({"alarm_volume": 2})");
    EXPECT_NE(error(R"({"alarm_sound": ""})").find("alarm_sound"), std::string::npos);
    EXPECT_NE(error(R"({"alarm": "x"})").find("alarm"), std::string::npos);
}

TEST(TrackingService, AStoppedTrackerIsNeverShownAsLive) {
    TrackingService tracking(qaSite());
    ASSERT_TRUE(tracking.start());
    waitFrames(tracking, 10);
    tracking.stop();
    // Later than the staleness limit: no pose is usable, every camera is MISSING.
    const auto s = tracking.snapshot(SteadyClock::now() + std::chrono::milliseconds(500));
    EXPECT_FALSE(s.running);
    for (const auto& t : s.tools) {
        EXPECT_FALSE(t.pose.has_value()) << t.name;
        EXPECT_FALSE(isUsable(t.status)) << t.name;
    }
    for (const auto& [name, status] : s.cameras) EXPECT_EQ(status, CameraStatus::MISSING) << name;
}

// The site's safety.stale_after_ms decides when a pose stops being live: 300 ms after the latest
// frame it is STALE under the default 100 ms limit, and still usable under a 1000 ms one.
TEST(TrackingService, TheSiteSetsTheStaleLimit) {
    for (const double limit_ms : {100.0, 1000.0}) {
        auto site = qaSite();
        site.safety.stale_after_ms = limit_ms;
        TrackingService tracking(site);
        EXPECT_DOUBLE_EQ(tracking.staleAfterMs(), limit_ms);
        ASSERT_TRUE(tracking.start()) << tracking.lastError();
        waitFrames(tracking, 5);
        const auto s = tracking.snapshot(SteadyClock::now() + std::chrono::milliseconds(300));
        ASSERT_FALSE(s.tools.empty());
        for (const auto& t : s.tools) {
            if (limit_ms < 300.0) {
                EXPECT_EQ(t.status, ToolStatus::STALE) << t.name;
                EXPECT_FALSE(t.pose.has_value()) << t.name;
            } else {
                EXPECT_TRUE(isUsable(t.status)) << t.name << " " << toString(t.status);
            }
        }
        tracking.stop();
    }
}

TEST(TrackingService, AMissingTrackerPluginIsAMessageNotACrash) {
    auto site = qaSite();
    site.tracker->plugin = "no_such_tracker";
    TrackingService tracking(site);
    EXPECT_FALSE(tracking.start());
    EXPECT_NE(tracking.lastError().find("no_such_tracker"), std::string::npos) << tracking.lastError();
    const auto s = tracking.snapshot();
    EXPECT_FALSE(s.running);
    bool alarm = false;
    for (const auto& e : tracking.eventsSince(0)) alarm = alarm || e.event.severity == kernel::Severity::Alarm;
    EXPECT_TRUE(alarm);
}

TEST(QaDriver, OnlyForSimulatorSitesWithARemoteChannel) {
    std::string why;
    auto site = kernel::loadSiteConfig(fs::path(TRIDENT_SOURCE_DIR) / "resources" / "sites" / "simulator.json");
    EXPECT_FALSE(QaDriver::forSite(site, "handpiece", "reference", &why).has_value());
    EXPECT_NE(why.find("remote"), std::string::npos) << why;
    EXPECT_TRUE(QaDriver::forSite(qaSite(), "handpiece", "reference", &why).has_value()) << why;
}

TEST(CaseModel, ABadCbctFolderIsRefusedWithAClearMessage) {
    CaseModel model(workDir("bad-cbct-case"));
    const fs::path empty = workDir("empty-folder");
    try {
        model.loadImage(empty);
        FAIL() << "expected a ConfigError";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("no DICOM image series"), std::string::npos) << e.what();
    }
    EXPECT_THROW(model.loadImage("/no/such/folder"), ConfigError);
    EXPECT_FALSE(model.image().has_value());
}

// The whole procedure with the simulated operator, through the model only.
TEST(CaseModel, TheWholeCaseMatchesTheSimulatedTruthAndReopens) {
    const fs::path case_dir = workDir("case");
    auto site = qaSite();
    TrackingService tracking(site);
    auto qa = QaDriver::forSite(site, tracking.instrumentTool(), tracking.referenceTool());
    ASSERT_TRUE(qa.has_value());
    ASSERT_TRUE(tracking.start());
    {
        CaseModel model(case_dir);
        // 1. Image: the volume and the 8 fiducials of the tube, found within 0.3 mm of the truth.
        model.loadImage(phantomDir() / "dicom");
        const auto& img = *model.image();
        ASSERT_EQ(img.fiducials_mm.size(), 8u);
        ASSERT_TRUE(img.truth.has_value());
        for (std::size_t k = 0; k < 8; ++k) EXPECT_LT((img.fiducials_mm[k] - img.truth->fiducials_mm[k]).norm(), 0.3) << k;
        model.completeLoadImage();
        // 2. Plan at the 46 site, with the nerve finding from the traced canal.
        const auto s = model.suggestedPlan("GBL-3.3x8");
        ASSERT_TRUE(s.has_value());
        const auto& plan = model.setPlan("GBL-3.3x8", s->first, s->second);
        EXPECT_NEAR((plan.apex_mm - plan.entry_mm).norm(), 8.0, 1e-6);
        bool nerve = false;
        for (const auto& f : plan.findings) nerve = nerve || f.name == "nerve_distance";
        EXPECT_TRUE(nerve);
        model.completePlan();
        // 3. Pivot: progress reaches ready, and the calibrated tip is the tool's true tip.
        qa->pivot();
        waitFrames(tracking, 3);
        tracking.startRecording();
        waitFrames(tracking, 150);
        const auto poses = tracking.stopRecording().instrument_poses;
        const auto progress = CaseModel::pivotProgress(poses);
        EXPECT_TRUE(progress.ready) << progress.samples << " samples, " << progress.spread_deg << " deg";
        const auto outcome = model.calibratePivot(poses, tool(site, "handpiece"));
        EXPECT_LT((outcome.instrument.tip_mm - *tool(site, "handpiece").tip).norm(), 0.3);
        model.completeCalibration();
        // 4. Registration: touch every fiducial (0.05 mm off); FRE small, one point redone.
        for (std::size_t k = 0; k < 8; ++k) {
            qa->touch(img.truth->fiducials_mm[k], 0.05, static_cast<unsigned>(k + 1));
            waitFrames(tracking, 3);
            tracking.startRecording();
            waitFrames(tracking, 10);
            model.touchFiducial(k, tracking.stopRecording().instrument_in_reference);
        }
        ASSERT_TRUE(model.registration().result.has_value());
        EXPECT_LT(model.registration().result->fre_rms_mm, 0.3);
        // Redo F3 from 2 mm off: it is excluded as an outlier and offered for a re-touch, the registration
        // comes from the other 7; redo it right: it is used again.
        const auto touchAt = [&](const Eigen::Vector3d& at, double off_mm, unsigned seed) {
            qa->touch(at, off_mm, seed);
            waitFrames(tracking, 3);
            tracking.startRecording();
            waitFrames(tracking, 10);
            return tracking.stopRecording().instrument_in_reference;
        };
        model.touchFiducial(2, touchAt(img.truth->fiducials_mm[2], 2.0, 77));
        ASSERT_TRUE(model.registration().result.has_value()) << model.registration().refusal;
        EXPECT_TRUE(std::isnan(model.registration().fre_mm[2]));
        EXPECT_EQ(model.registration().result->points_used, 7);
        EXPECT_EQ(model.registration().retouch, (std::vector<std::size_t>{2}));
        model.touchFiducial(2, touchAt(img.truth->fiducials_mm[2], 0.05, 3));
        EXPECT_LT(model.registration().fre_mm[2], 0.3);
        EXPECT_TRUE(model.registration().retouch.empty());
        // The site's limits: beyond them there is no registration, the refusal says why, and it cannot be
        // accepted.
        model.setRegistrationLimits({0.01, 0.02, 1.0});
        EXPECT_FALSE(model.registration().result.has_value());
        EXPECT_NE(model.registration().refusal.find("registration.max_fre_mm 0.01"), std::string::npos)
            << model.registration().refusal;
        EXPECT_FALSE(model.registration().retouch.empty());
        EXPECT_THROW(model.completeRegistration(), navigation::WorkflowRefused);
        model.setRegistrationLimits({});
        ASSERT_TRUE(model.registration().result.has_value());
        // Verification at a landmark not used (the 46 crest): 0.05 mm off passes; 2 mm off raises the
        // alarm and blocks accepting until it is touched again within the limit.
        const Eigen::Vector3d crest = img.truth->site46_crest_mm;
        const auto& ok = model.verifyLandmark(crest, touchAt(crest, 0.05, 5));
        EXPECT_FALSE(ok.alarm);
        EXPECT_LT(ok.distance_mm, 0.4);
        const auto& off = model.verifyLandmark(crest, touchAt(crest, 2.0, 6));
        EXPECT_TRUE(off.alarm);
        EXPECT_NEAR(off.distance_mm, 2.0, 0.4);
        EXPECT_THROW(model.completeRegistration(), navigation::WorkflowRefused);
        EXPECT_FALSE(model.verifyLandmark(crest, touchAt(crest, 0.05, 7)).alarm);
        // The registration recovers the QA mounting of the jaw on the template (image -> reference).
        const Eigen::Isometry3d ref_to_image(model.referenceToImage()->matrix());
        const Eigen::Isometry3d err = ref_to_image * qa->imageToReference();
        EXPECT_LT((err * plan.apex_mm - plan.apex_mm).norm(), 0.4);
        model.completeRegistration();
        // The app's registration reads as the CLI's (`trident run --case`, `trident case`).
        EXPECT_NO_THROW(navigation::checkStepResult(navigation::Step::REGISTER,
                                                    model.workflow().result(navigation::Step::REGISTER), "register.json"));
        // 5. Navigate while the QA hand drills 0.8 mm off and 3 degrees tilted.
        tracking.setNavigator(model.makeNavigator("handpiece", "reference", tracking.staleAfterMs(),
                                                    &tracking.session().events()));
        qa->hover(plan.entry_mm, plan.apex_mm);
        waitFrames(tracking, 10);
        auto snap = tracking.snapshot();
        ASSERT_TRUE(snap.navigation.has_value());
        EXPECT_EQ(snap.navigation->state, navigation::GuidanceState::VALID) << snap.navigation->reason;
        ASSERT_TRUE(snap.navigation->guidance.has_value());
        EXPECT_NEAR(snap.navigation->guidance->depth_mm, -5.0, 0.4);
        const auto truth = qa->drill(plan.entry_mm, plan.apex_mm, 0.8, 3.0, 0.0, 8.0);
        waitFrames(tracking, 130);  // down 8 mm and back up at 8 mm/s
        tracking.setNavigator(nullptr);
        model.completeNavigation(tracking.drilledPath());
        EXPECT_GT(model.drilledPath().size(), 50u);
        // 6. Verify: the report matches the simulated truth.
        const auto& v = model.verify();
        const auto expected = deviation::computeDeviation(plan.entry_mm, plan.apex_mm, truth.entry_mm, truth.apex_mm);
        EXPECT_NEAR(expected.entry_mm, 0.8, 1e-9);
        EXPECT_NEAR(v.deviation.entry_mm, expected.entry_mm, 0.35);
        EXPECT_NEAR(v.deviation.exit_mm, expected.exit_mm, 0.45);
        EXPECT_NEAR(v.deviation.angle_deg, expected.angle_deg, 0.6);
        // 6b. As clinics measure it: a post-op CBCT of the jaw with the implant along the drilled path, through
        // the site's post-op evaluator (its accuracy on held-out pairs: 0.15 mm, 0.5 deg; docs/evaluation.md).
        const auto postop = writePostopScan(workDir("postop-scan") / "dicom", truth.entry_mm, truth.apex_mm, plan.implant.diameter_mm);
        const auto& m = model.verifyFromPostop(postop);
        EXPECT_NEAR(m.deviation.entry_mm, expected.entry_mm, 0.15);
        EXPECT_NEAR(m.deviation.exit_mm, expected.exit_mm, 0.15);
        EXPECT_NEAR(m.deviation.angle_deg, expected.angle_deg, 0.5);
        EXPECT_EQ(m.postop_dir, fs::absolute(postop));
        ASSERT_FALSE(m.figures.empty());
        EXPECT_TRUE(fs::exists(m.figures.front())) << m.figures.front();
        EXPECT_THROW(model.verifyFromPostop(case_dir / "no-such-scan"), ConfigError);
        EXPECT_EQ(model.verification()->postop_dir, fs::absolute(postop)) << "a failed evaluation keeps the last";
        model.completeVerify();
        EXPECT_EQ(model.workflow().result(navigation::Step::VERIFY).at("measured").at("source"), "post-op CBCT");
        for (auto step : navigation::kAllSteps) EXPECT_TRUE(model.workflow().done(step)) << navigation::toString(step);
    }
    // Reopened: every step restored from the case folder.
    CaseModel reopened(case_dir);
    EXPECT_TRUE(reopened.restore().empty());
    ASSERT_TRUE(reopened.plan().has_value());
    EXPECT_EQ(reopened.plan()->implant.id, "GBL-3.3x8");
    ASSERT_TRUE(reopened.instrument().has_value());
    ASSERT_TRUE(reopened.registration().result.has_value());
    ASSERT_TRUE(reopened.verification().has_value());
    EXPECT_GT(reopened.verification()->deviation.entry_mm, 0.4);
}

// Marker-free: three landmarks picked in the image and touched, then the teeth traced with the tip (the
// simulator's held-out trace, 0.1 mm noise); the site's trace method registers within its accuracy at the
// implant site, and the case reopens with the same registration.
TEST(CaseModel, RegistersFromLandmarksAndATraceOfTheTeethAndReopens) {
    const fs::path case_dir = workDir("trace-case");
    const Eigen::Isometry3d reference_to_image = phantom::randomPose(7);
    Eigen::Vector3d site = Eigen::Vector3d::Zero();
    Eigen::Matrix4d registered = Eigen::Matrix4d::Zero();
    {
        CaseModel model(case_dir);
        model.loadImage(phantomDir() / "dicom");
        model.completeLoadImage();
        const auto& truth = *model.image()->truth;
        site = truth.site46_crest_mm;
        InstrumentModel pointer;
        pointer.name = "pointer";
        pointer.tool = "handpiece";
        pointer.tip_mm = Eigen::Vector3d(0.0, 0.0, 100.0);
        pointer.drill_model_to_tool = RigidTransform(frames::kDrillModel, "handpiece");
        pointer.drill_lengths_mm = {20.0};
        instrument_calibration::saveInstrumentFile(pointer, case_dir / "pointer.json");
        model.loadInstrument(case_dir / "pointer.json");
        model.completeCalibration();

        const auto methods = model.registrationMethods();
        ASSERT_NE(std::find(methods.begin(), methods.end(), "trace_registration"), methods.end());
        model.setRegistrationMethod("trace_registration");
        EXPECT_EQ(model.registrationInputKind(), "trace");
        phantom::TraceSimulationOptions o;
        o.reference_to_image = reference_to_image;
        const auto trace = phantom::simulateTrace(truth, o);
        const std::size_t fiducials = model.registration().points_mm.size();
        for (std::size_t k = 0; k < trace.landmarks_image.size(); ++k) {
            EXPECT_EQ(model.addLandmark(trace.landmarks_image[k]), fiducials + k);
            model.setTouchedPoint(fiducials + k, trace.landmarks_reference[k]);
        }
        EXPECT_FALSE(model.registration().result.has_value()) << "no trace yet";
        // The recorded poses of the pointer (tip at each traced point), as the Register step hands them over.
        std::vector<Eigen::Isometry3d> poses;
        for (const auto& p : trace.points_reference) {
            Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
            m.translation() = p - pointer.tip_mm;
            poses.push_back(m);
            poses.push_back(m);  // a tip at rest adds one point
        }
        const auto tips = model.traceTips(poses, 0.0);
        EXPECT_EQ(tips.size(), trace.points_reference.size());
        model.setTrace(tips);
        const auto& reg = model.registration();
        ASSERT_TRUE(reg.result.has_value()) << reg.refusal;
        ASSERT_TRUE(reg.result->surface_rms_mm.has_value());
        EXPECT_LT(*reg.result->surface_rms_mm, 0.15);
        const Eigen::Vector3d at_site = reg.result->moving_to_fixed.applyToPoint(reference_to_image.inverse() * site);
        EXPECT_LT((at_site - site).norm(), 0.2) << "the trace method's worst case over 20 seeds";
        registered = reg.result->moving_to_fixed.matrix().matrix();

        // A trace of one flat tooth surface is refused with the reason; the registration is gone until retraced.
        phantom::TraceSimulationOptions flat = o;
        flat.flat = true;
        flat.teeth = {47};
        model.setTrace(phantom::simulateTrace(truth, flat).points_reference);
        EXPECT_FALSE(model.registration().result.has_value());
        EXPECT_FALSE(model.registration().refusal.empty());
        EXPECT_THROW(model.completeRegistration(), navigation::WorkflowRefused);
        model.setTrace(tips);
        ASSERT_TRUE(model.registration().result.has_value());
        model.completeRegistration();
    }
    CaseModel reopened(case_dir);
    EXPECT_TRUE(reopened.restore().empty());
    EXPECT_EQ(reopened.registrationMethod(), "trace_registration");
    EXPECT_EQ(reopened.registration().landmarks, 3u);
    ASSERT_TRUE(reopened.registration().result.has_value()) << reopened.registration().refusal;
    EXPECT_TRUE(reopened.registration().result->moving_to_fixed.matrix().matrix().isApprox(registered, 1e-9));
}

TEST(Panoramic, TheFittedArchFollowsTheTeethAndTheReformatShowsThem) {
    phantom::PhantomOptions o;
    o.voxel_mm = 0.5;
    const auto ph = phantom::generateJawPhantom(o);
    const auto arch = fitArch(ph.volume);
    ASSERT_TRUE(arch.has_value());
    EXPECT_GT(arch->a, 0.0);  // opens posteriorly (+y in LPS)
    const auto pano = makePanoramic(ph.volume, *arch);
    EXPECT_GT(pano.width, 100);
    EXPECT_GT(pano.height, 50);
    for (const auto& t : ph.truth.teeth) {
        const Eigen::Vector3d at = pano.locate(t.crown_mm);
        EXPECT_LT(at.z(), 3.0) << "tooth " << t.fdi << " is " << at.z() << " mm off the arch";
        // The crown is dense in the reformat, 2 mm below its occlusal end.
        const auto u = static_cast<std::size_t>(at.x());
        const auto v = static_cast<std::size_t>(std::max(0.0, at.y() + 2.0 / pano.pixel_mm));
        EXPECT_GT(pano.hu[v * static_cast<std::size_t>(pano.width) + u], 300) << "tooth " << t.fdi;
    }
}

TEST(LiveTouches, EachHoldOfTheTipIsOneTouchAtTheTouchedPoint) {
    auto site = qaSite();
    TrackingService tracking(site);
    auto qa = QaDriver::forSite(site, tracking.instrumentTool(), tracking.referenceTool());
    ASSERT_TRUE(qa.has_value());
    ASSERT_TRUE(tracking.start());
    const Eigen::Vector3d tip = *tool(site, "handpiece").tip;
    LiveTouches live(tracking.instrumentTool(), tracking.referenceTool());
    std::vector<igt::Touch> taken;
    const auto feed = [&](double seconds) {
        const auto end = SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(seconds));
        while (SteadyClock::now() < end) {
            if (auto u = live.update(tracking.snapshot(), tip)) taken.push_back(u->taken);
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
    };
    // Two beads held 1.5 s each (0.05 mm off), the hand moving to its rest pose in between.
    const std::vector<Eigen::Vector3d> beads = {{-20, 10, 8}, {15, 25, 9}};
    for (std::size_t k = 0; k < beads.size(); ++k) {
        qa->touch(beads[k], 0.05, static_cast<unsigned>(k + 11));
        feed(1.5);
        EXPECT_TRUE(live.current().has_value()) << "no touch in progress while holding bead " << k + 1;
        qa->rest();
        feed(0.3);
    }
    // Each bead is one touch, at the bead (reference frame) within the touch error and tracking noise.
    std::vector<Eigen::Vector3d> at_beads;
    for (const auto& b : beads) {
        const Eigen::Vector3d in_ref = qa->imageToReference() * b;
        const auto near = std::count_if(taken.begin(), taken.end(),
                                        [&](const igt::Touch& t) { return (t.point - in_ref).norm() < 0.3; });
        EXPECT_EQ(near, 1) << "bead at " << in_ref.transpose() << ": " << taken.size() << " touches taken";
    }
    EXPECT_GT(live.toleranceMm(), 0.0);
}
