// One tool's poses from a sequence file, as `trident calibrate pivot` and `trident register` take
// them: skipped frames counted, relative poses composed, bad rotations named by line, dwell points.
#include <gtest/gtest.h>

#include "test_util.hpp"
#include "trident/igt/sequence_file.hpp"
#include "trident/igt/tracking_sequence.hpp"
#include "trident/instrument_calibration/pivot.hpp"
#include "trident/sdk/errors.hpp"

using namespace trident;
using namespace trident::igt;

namespace {

// A pivot recording: the tip (tool frame) stays on `pivot` (tracker frame) while the tool tilts.
// Frame i % 10 == 7 is MISSING, i % 10 == 9 is BAD_FIT (PLUS INVALID), i % 10 == 8 DEGRADED (PLUS OK).
std::filesystem::path pivotRecording(const std::filesystem::path& dir, const Eigen::Vector3d& tip,
                                     const Eigen::Vector3d& pivot, std::size_t n) {
    const auto file = dir / "pivot.mha";
    SequenceWriter w(file);
    for (std::size_t i = 0; i < n; ++i) {
        const double a = 2.0 * M_PI * static_cast<double>(i) / 60.0;
        const double tilt = 0.35 + 0.1 * std::sin(0.3 * static_cast<double>(i));
        Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
        m.linear() = (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
        m.translation() = pivot - m.linear() * tip;
        TrackingFrame f;
        f.timestamp.frame_index = i;
        ToolPose p;
        p.name = "handpiece";
        p.status = i % 10 == 7 ? ToolStatus::MISSING
                   : i % 10 == 9 ? ToolStatus::BAD_FIT
                   : i % 10 == 8 ? ToolStatus::DEGRADED
                                 : ToolStatus::OK;
        if (p.status != ToolStatus::MISSING) p.pose = RigidTransform("handpiece", frames::kTracker, m);
        f.tools = {p};
        w.append(toSequenceFrame(f, static_cast<double>(i) / 60.0));
    }
    return file;
}

}  // namespace

TEST(ToolPoses, PivotCalibrationFromASequenceFileSkipsFramesThatAreNotOk) {
    const auto dir = igt_test::tempDir("pivot");
    const Eigen::Vector3d tip(1.5, -2.0, 160.0), pivot(20.0, -10.0, 880.0);
    const auto file = pivotRecording(dir, tip, pivot, 300);
    const auto rec = readToolPoses(file, "handpiece");
    EXPECT_EQ(rec.frames, 300U);
    EXPECT_EQ(rec.transform_name, "handpieceToTracker");
    EXPECT_EQ(rec.samples.size(), 240U);  // OK and DEGRADED (PLUS OK)
    EXPECT_EQ(rec.skipped, 60U);
    EXPECT_EQ(rec.skipped_by_status, (std::map<std::string, std::size_t>{{"BAD_FIT", 30}, {"MISSING", 30}}));
    EXPECT_EQ(rec.summary(), "240 of 300 frames used (handpieceToTracker); 60 skipped: BAD_FIT 30, MISSING 30");
    EXPECT_EQ(rec.samples.size(), rec.timestamps_s.size());
    EXPECT_EQ(rec.samples.front().source, file.string() + ":20");  // frame 0's transform field, after 16 header lines
    EXPECT_DOUBLE_EQ(rec.timestamps_s[1], 1.0 / 60.0);
    // What `trident calibrate pivot FILE.mha --tool handpiece` computes from it.
    const auto result = instrument_calibration::calibratePivot(rec.poses());
    EXPECT_LT((result.tip_offset_mm - tip).norm(), 1e-6);
    EXPECT_LT((result.pivot_point_mm - pivot).norm(), 1e-6);

    ToolPoseOptions strict;
    strict.strict_ok = true;
    const auto only_ok = readToolPoses(file, "handpiece", strict);
    EXPECT_EQ(only_ok.samples.size(), 210U);
    EXPECT_EQ(only_ok.skipped_by_status.at("DEGRADED"), 30U);
    // The full transform name works too.
    EXPECT_EQ(readToolPoses(file, "handpieceToTracker").samples.size(), 240U);
}

TEST(ToolPoses, RelativeToAReferenceToolComposesBothTransforms) {
    const auto dir = igt_test::tempDir("compose");
    const auto file = dir / "two.mha";
    {
        SequenceWriter w(file);
        for (std::uint64_t i = 0; i < 40; ++i) w.append(toSequenceFrame(igt_test::streamFrame(i), 0.01 * static_cast<double>(i)));
    }
    ToolPoseOptions o;
    o.reference = "reference";
    const auto rec = readToolPoses(file, "handpiece", o);
    EXPECT_EQ(rec.transform_name, "handpieceToTracker + referenceToTracker");
    ASSERT_FALSE(rec.samples.empty());
    // Frame 0 is OK for both: the sample is reference^-1 * handpiece.
    const auto f0 = igt_test::streamFrame(0);
    const Eigen::Isometry3d expect = f0.tools[1].pose->matrix().inverse() * f0.tools[0].pose->matrix();
    EXPECT_LT((rec.samples[0].pose.matrix() - expect.matrix()).cwiseAbs().maxCoeff(), 1e-9);
    // Frames where the reference is MISSING are skipped as such.
    EXPECT_GT(rec.skipped_by_status.count("reference MISSING"), 0U);
    std::size_t used = 0;
    for (std::uint64_t i = 0; i < 40; ++i) {
        const auto f = igt_test::streamFrame(i);
        used += (plusStatusOf(f.tools[0].status) == PlusStatus::OK && f.tools[0].pose && f.tools[1].pose) ? 1 : 0;
    }
    EXPECT_EQ(rec.samples.size(), used);
}

TEST(ToolPoses, ErrorsNameTheToolTheTransformsAndTheLine) {
    const auto dir = igt_test::tempDir("poseerr");
    const auto file = pivotRecording(dir, {0, 0, 100}, {0, 0, 900}, 20);
    try {
        readToolPoses(file, "stylus");
        FAIL();
    } catch (const ConfigError& e) {
        EXPECT_EQ(std::string(e.what()),
                  file.string() + ": no transform stylusToTracker for tool 'stylus'; the file has: handpieceToTracker");
    }
    // A sheared rotation in an OK frame.
    const auto bad = dir / "shear.mha";
    igt_test::writeText(bad, "ObjectType = Image\nNDims = 3\nDimSize = 0 0 1\n"
                             "Seq_Frame0000_Timestamp = 0\n"
                             "Seq_Frame0000_StylusToTrackerTransform = 1 0.2 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n"
                             "Seq_Frame0000_StylusToTrackerTransformStatus = OK\nElementDataFile = LOCAL\n");
    try {
        readToolPoses(bad, "Stylus");
        FAIL();
    } catch (const ConfigError& e) {
        EXPECT_EQ(e.where(), bad.string() + ":5");
        EXPECT_NE(std::string(e.what()).find("not a rotation"), std::string::npos) << e.what();
    }
    // No OK frame at all.
    const auto none = dir / "none.mha";
    igt_test::writeText(none, "ObjectType = Image\nNDims = 3\nDimSize = 0 0 1\n"
                              "Seq_Frame0000_Timestamp = 0\n"
                              "Seq_Frame0000_StylusToTrackerTransform = 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n"
                              "Seq_Frame0000_StylusToTrackerTransformStatus = MISSING\nElementDataFile = LOCAL\n");
    try {
        readToolPoses(none, "Stylus");
        FAIL();
    } catch (const ConfigError& e) {
        EXPECT_EQ(std::string(e.what()), none.string() + ": no frame of StylusToTracker has the status OK (0 of 1 frames "
                                                          "used (StylusToTracker); 1 skipped: MISSING 1)");
    }
}

TEST(ToolPoses, DwellPointsFindEachFiducialTouchedByThePointer) {
    // A pointer rests on 4 fiducials (with 0.05 mm jitter) for 1 s each at 60 Hz, moving 0.5 s between them.
    const std::vector<Eigen::Vector3d> fiducials = {{0, 0, 0}, {30, 0, 5}, {30, 25, 0}, {-10, 20, 8}};
    const Eigen::Vector3d tip(0, 0, 120);
    const auto dir = igt_test::tempDir("dwell");
    const auto file = dir / "touch.mha";
    std::mt19937 rng(3);
    std::normal_distribution<double> jitter(0.0, 0.05);
    {
        SequenceWriter w(file);
        std::size_t i = 0;
        for (std::size_t k = 0; k < fiducials.size(); ++k) {
            for (int s = 0; s < 90; ++s, ++i) {
                const bool moving = s >= 60;
                Eigen::Vector3d target = fiducials[k] + Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
                if (moving) target = fiducials[k] + (fiducials[(k + 1) % fiducials.size()] - fiducials[k]) * ((s - 59) / 31.0);
                Eigen::Isometry3d m = igt_test::pose(0.2 * static_cast<double>(k), 0.1, 0.0, Eigen::Vector3d::Zero());
                m.translation() = target - m.linear() * tip;
                TrackingFrame f;
                ToolPose p;
                p.name = "pointer";
                p.status = (s == 30) ? ToolStatus::MISSING : ToolStatus::OK;  // one dropout inside each dwell
                if (p.status == ToolStatus::OK) p.pose = RigidTransform("pointer", frames::kTracker, m);
                f.tools = {p};
                w.append(toSequenceFrame(f, static_cast<double>(i) / 60.0));
            }
        }
    }
    const auto rec = readToolPoses(file, "pointer");
    const auto dwells = detectTouches(rec, tip).touches;
    ASSERT_EQ(dwells.size(), fiducials.size());
    for (std::size_t k = 0; k < fiducials.size(); ++k) {
        EXPECT_LT((dwells[k].point - fiducials[k]).norm(), 0.05) << "fiducial " << k;
        EXPECT_GE(dwells[k].frames, 55U);
        EXPECT_LT(dwells[k].rms_mm, 0.15);
    }
}
