// The navigator composes the chain tool -> tracker -> reference -> image with the frames each transform was
// made with: a chain that does not close gives INVALID guidance with the reason and an alarm, never numbers.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "nav_fixture.hpp"
#include "trident/navigation/session_log.hpp"

using namespace trident;
using namespace trident::navigation;
using namespace trident::navigation::test;

namespace {

const Alarm* findAlarm(const NavigationFrame& f, const std::string& name) {
    for (const auto& a : f.alarms) {
        if (a.name == name) return &a;
    }
    return nullptr;
}

void expectRefused(const NavigationFrame& f) {
    EXPECT_EQ(f.state, GuidanceState::INVALID);
    EXPECT_FALSE(f.guidance) << "numbers from a chain that does not close";
    EXPECT_NE(f.reason.find("frame mismatch: "), std::string::npos) << f.reason;
    const Alarm* a = findAlarm(f, "frame_mismatch");
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a->severity, kernel::Severity::Alarm);
}

// The same frame with one tool's pose re-labelled.
TrackingFrame relabel(TrackingFrame f, std::size_t tool, const std::string& from, const std::string& to) {
    f.tools[tool].pose = RigidTransform(from, to, f.tools[tool].pose->matrix());
    return f;
}

}  // namespace

TEST(NavigatorFrames, AToolPoseInAnotherFrameIsRefusedWithTheReason) {
    kernel::EventBus bus;
    std::vector<kernel::Event> events;
    bus.subscribe([&](const kernel::Event& e) { events.push_back(e); });
    Navigator nav(drill(), registration(), plan(), {}, &bus);
    const auto good = frameWithTip({1.5, 0, 4}, Eigen::Vector3d::UnitZ());
    ASSERT_EQ(nav.update(good).state, GuidanceState::VALID);

    // The handpiece reported in the left camera's frame: the numbers would be those of a tip 900 mm off.
    const auto f = nav.update(relabel(good, 0, "handpiece", "left"));
    expectRefused(f);
    EXPECT_NE(f.reason.find("'left'"), std::string::npos) << f.reason;
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].type, "alarm");
    EXPECT_EQ(events[0].source, "frame_mismatch");

    // The reference's pose carries another tool's frame.
    expectRefused(nav.update(relabel(good, 1, "handpiece", frames::kTracker)));
    // The reference reported in the image frame (a registration mistaken for a pose).
    expectRefused(nav.update(relabel(good, 1, "reference", frames::kImage)));

    // The next good frame is VALID again and the alarm clears.
    const auto back = nav.update(good);
    EXPECT_EQ(back.state, GuidanceState::VALID) << back.reason;
    EXPECT_EQ(events.back().type, "alarm_cleared");
    EXPECT_EQ(events.back().source, "frame_mismatch");
}

TEST(NavigatorFrames, AnInstrumentCalibratedOnAnotherToolIsRefused) {
    InstrumentModel pointer = drill();
    pointer.tool = "pointer";  // tip and axis in the pointer's frame, applied to the handpiece's pose
    pointer.drill_model_to_tool = RigidTransform(frames::kDrillModel, "pointer");
    Navigator nav(pointer, registration(), plan());
    const auto f = nav.update(frameWithTip({0, 0, 2}, Eigen::Vector3d::UnitZ()));
    expectRefused(f);
    EXPECT_NE(f.reason.find("'pointer'"), std::string::npos) << f.reason;
}

TEST(NavigatorFrames, ARegistrationFromTheTrackerIsRefused) {
    // Given to the navigator: refused when it is made.
    EXPECT_THROW(Navigator(drill(), RigidTransform(frames::kTracker, frames::kImage, registration().matrix()), plan()),
                 FrameMismatchError);
    // Composed by hand: the chain does not close.
    const auto f = frameWithTip({0, 0, 2}, Eigen::Vector3d::UnitZ());
    const RigidTransform tracker_to_image(frames::kTracker, frames::kImage, registration().matrix());
    EXPECT_THROW(instrumentToImage(tracker_to_image, *f.tools[1].pose, *f.tools[0].pose, "reference"),
                 FrameMismatchError);
    // The poses swapped: (handpiece -> tracker)^-1 * (reference -> tracker) is reference -> handpiece.
    EXPECT_THROW(instrumentToImage(registration(), *f.tools[0].pose, *f.tools[1].pose, "reference"),
                 FrameMismatchError);
    // Composed the wrong way round: (A->B) * (B->C).
    EXPECT_THROW(f.tools[0].pose->inverse() * registration(), FrameMismatchError);
}

TEST(NavigatorFrames, TheCheckedChainGivesTheNumbersOfTheMatrices) {
    Navigator nav(drill(), registration(), plan());
    const Eigen::Vector3d tip_ref(0.7, -0.4, 3.0), axis_ref(0.1, 0.05, 1.0);
    const auto frame = frameWithTip(tip_ref, axis_ref);
    const auto f = nav.update(frame);
    ASSERT_EQ(f.state, GuidanceState::VALID) << f.reason;
    ASSERT_TRUE(f.guidance);
    // The bare-matrix chain the navigator used to compute.
    const Eigen::Isometry3d m = registration().matrix() * frame.tools[1].pose->matrix().inverse(Eigen::Isometry) *
                                frame.tools[0].pose->matrix();
    const auto expected = computeGuidance(m * drill().tip_mm, m.linear() * drill().axis, plan());
    EXPECT_NEAR((f.guidance->tip_mm - expected.tip_mm).norm(), 0.0, 1e-12);
    EXPECT_NEAR(f.guidance->angle_deg, expected.angle_deg, 1e-12);
    EXPECT_NEAR(f.guidance->lateral_mm, expected.lateral_mm, 1e-12);
    EXPECT_NEAR(f.guidance->depth_mm, expected.depth_mm, 1e-12);
    // And the truth: the tip sits at tip_ref in the reference frame, the image is the reference shifted.
    EXPECT_NEAR((f.guidance->tip_mm - (tip_ref + Eigen::Vector3d(10, 20, 30))).norm(), 0.0, 1e-9);
    EXPECT_NEAR(f.guidance->depth_mm, 3.0, 1e-9);
    EXPECT_GT(f.guidance->angle_deg, 3.0);
}

TEST(NavigatorFrames, AReferenceToolOfAnotherNameIsTheReferenceFrame) {
    NavigatorOptions o;
    o.reference_tool = "jaw";
    Navigator nav(drill(), registration(), plan(), o);
    auto frame = relabel(frameWithTip({1.5, 0, 4}, Eigen::Vector3d::UnitZ()), 1, "jaw", frames::kTracker);
    frame.tools[1].name = "jaw";
    const auto f = nav.update(frame);
    ASSERT_EQ(f.state, GuidanceState::VALID) << f.reason;
    EXPECT_NEAR((f.guidance->tip_mm - Eigen::Vector3d(11.5, 20, 34)).norm(), 0.0, 1e-9);
    // But the tool called "jaw" must carry the jaw's frame.
    expectRefused(nav.update(relabel(frame, 1, "reference", frames::kTracker)));
}

TEST(NavigatorFrames, TheSessionLogKeepsTheFramesAndReplaysTheRefusals) {
    const auto dir = std::filesystem::temp_directory_path() / ("trident_nav_frames_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto path = dir / "frames.jsonl";
    {
        Navigator nav(drill(), registration(), plan());
        SessionLogWriter log(path, nav);
        for (int i = 0; i < 6; ++i) {
            auto frame = frameWithTip({0.2 * i, 0, 0.5 * i}, Eigen::Vector3d::UnitZ());
            frame.timestamp.frame_index = static_cast<std::uint64_t>(i);
            if (i % 2 == 1) frame = relabel(frame, 0, "handpiece", "left");
            log.writeFrame(frame, nav.update(frame), 0.0);
        }
    }
    const auto log = readSessionLog(path);
    EXPECT_EQ(log.header.at("reference_to_image_frames"), config::Json::array({"reference", "image"}));
    int refused = 0;
    for (const auto& f : log.frames) refused += f.navigation["reason"].get<std::string>().rfind("frame mismatch: ", 0) == 0;
    EXPECT_EQ(refused, 3);
    const auto r = replay(log);
    EXPECT_EQ(r.frames, 6);
    EXPECT_EQ(r.mismatches, 0) << (r.first_differences.empty() ? "" : r.first_differences[0]);
    // A header whose registration is tracker -> image is refused, naming where.
    auto tampered = log;
    tampered.header["reference_to_image_frames"] = config::Json::array({"tracker", "image"});
    try {
        navigatorFromLog(tampered);
        ADD_FAILURE() << "a tracker->image registration was accepted";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("tracker->image"), std::string::npos) << e.what();
    }
    std::filesystem::remove_all(dir);
}
