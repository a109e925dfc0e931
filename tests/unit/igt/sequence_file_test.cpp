// PLUS sequence files: round trip through the writer and the reader, foreign (PLUS-written) files,
// and errors that name the file and the line.
#include <gtest/gtest.h>

#include "test_util.hpp"
#include "trident/igt/sequence_file.hpp"
#include "trident/igt/tracking_sequence.hpp"
#include "trident/sdk/errors.hpp"

using namespace trident;
using namespace trident::igt;

namespace {

const std::string kIdentity = "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1";

std::string plusHeader(const std::string& dims = "0 0 2") {
    return "ObjectType = Image\nNDims = 3\nAnatomicalOrientation = RAI\nBinaryData = True\n"
           "BinaryDataByteOrderMSB = False\nCompressedData = False\nDimSize = " + dims +
           "\nElementSpacing = 1 1 1\nElementType = MET_UCHAR\nKinds = domain domain list\n";
}

// What readSequence throws for `text`, or "" when it reads.
std::string errorOf(const std::filesystem::path& file, const std::string& text) {
    igt_test::writeText(file, text);
    try {
        readSequence(file);
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(SequenceFile, RecordThenReadGivesTheSamePosesStatusesAndCameras) {
    const auto dir = igt_test::tempDir("roundtrip");
    const auto file = dir / "rec.mha";
    const std::size_t n = 240;
    std::vector<TrackingFrame> frames;
    {
        SequenceWriter w(file);
        for (std::size_t i = 0; i < n; ++i) {
            frames.push_back(igt_test::streamFrame(i));
            w.append(toSequenceFrame(frames.back(), 0.003333 * static_cast<double>(i)));
        }
        EXPECT_EQ(w.frames(), n);
    }
    const Sequence seq = readSequence(file);
    ASSERT_EQ(seq.frames.size(), n);
    EXPECT_EQ(seq.dim_size[2], static_cast<std::int64_t>(n));
    EXPECT_EQ(seq.element_data_file, "LOCAL");
    EXPECT_EQ(seq.transformNames(), (std::vector<std::string>{"handpieceToTracker", "referenceToTracker"}));
    const std::vector<ReplayTool> tools = {{"handpiece", "handpieceToTracker"}, {"reference", "referenceToTracker"}};
    std::size_t with_pose = 0, without_pose = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const auto& sf = seq.frames[i];
        EXPECT_EQ(sf.frame_number, frames[i].timestamp.frame_index);
        EXPECT_NEAR(sf.timestamp_s, 0.003333 * static_cast<double>(i), 1e-12);
        const TrackingFrame back = toTrackingFrame(sf, tools);
        EXPECT_EQ(back.cameras, frames[i].cameras) << "frame " << i;
        ASSERT_EQ(back.tools.size(), 2U);
        for (std::size_t k = 0; k < 2; ++k) {
            const auto& a = frames[i].tools[k];
            const auto& b = back.tools[k];
            EXPECT_EQ(b.name, a.name);
            EXPECT_EQ(b.status, a.status) << "frame " << i << " tool " << a.name;
            ASSERT_EQ(b.pose.has_value(), a.pose.has_value()) << "frame " << i << " tool " << a.name;
            if (a.pose) {
                ++with_pose;
                EXPECT_EQ(b.pose->from(), a.name);
                EXPECT_EQ(b.pose->to(), frames::kTracker);
                EXPECT_LT((b.pose->matrix().matrix() - a.pose->matrix().matrix()).cwiseAbs().maxCoeff(), 1e-12);
            } else {
                ++without_pose;
            }
            EXPECT_EQ(b.fre_mm.has_value(), a.fre_mm.has_value());
            if (a.fre_mm) {
                EXPECT_DOUBLE_EQ(*b.fre_mm, *a.fre_mm);
            }
        }
        // PLUS's own status field.
        const auto& h = sf.transforms.at("handpieceToTracker");
        EXPECT_EQ(h.status, plusStatusOf(frames[i].tools[0].status));
    }
    EXPECT_GT(with_pose, 100U);
    EXPECT_GT(without_pose, 20U);  // MISSING, and non-usable statuses without a pose
}

TEST(SequenceFile, WritesRelativeTransformsWhenAReferenceIsGiven) {
    const auto dir = igt_test::tempDir("relative");
    const auto file = dir / "rel.mha";
    {
        SequenceWriter w(file);
        RecordOptions o;
        o.reference_tool = "reference";
        for (std::uint64_t i = 0; i < 20; ++i) w.append(toSequenceFrame(igt_test::streamFrame(i), 0.1 * static_cast<double>(i), o));
    }
    const auto seq = readSequence(file);
    EXPECT_EQ(seq.transformNames(),
              (std::vector<std::string>{"handpieceToTracker", "handpieceToreference", "referenceToTracker"}));
    const auto names = seq.transformNames();
    ASSERT_NE(std::find(names.begin(), names.end(), "handpieceToreference"), names.end());
    // Frame 0: both OK -> handpiece relative to reference = ref^-1 * handpiece.
    const auto f0 = igt_test::streamFrame(0);
    const auto& rel = seq.frames[0].transforms.at("handpieceToreference");
    const Eigen::Isometry3d expect = f0.tools[1].pose->matrix().inverse() * f0.tools[0].pose->matrix();
    EXPECT_LT((rel.matrix.matrix() - expect.matrix()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(rel.status, PlusStatus::OK);
    // Frame 16: the handpiece is OK but the reference MISSING -> the relative transform is MISSING.
    ASSERT_EQ(igt_test::streamFrame(16).tools[0].status, ToolStatus::OK);
    EXPECT_EQ(seq.frames[16].transforms.at("handpieceToreference").tool_status, ToolStatus::MISSING);
    EXPECT_EQ(seq.frames[16].transforms.at("handpieceToreference").status, PlusStatus::MISSING);
    EXPECT_FALSE(seq.frames[16].transforms.at("handpieceToreference").has_pose);
    // Frame 5: the handpiece's own unusable status (OUT_OF_VOLUME) wins over the reference's MISSING.
    EXPECT_EQ(seq.frames[5].transforms.at("handpieceToreference").tool_status, ToolStatus::OUT_OF_VOLUME);
}

TEST(SequenceFile, ReadsAPlusWrittenFileWithImagesAndForeignFields) {
    const auto dir = igt_test::tempDir("plus");
    const auto file = dir / "plus.mha";
    std::string text = plusHeader("2 2 2") + "UltrasoundImageOrientation = MF\n";
    for (int i = 0; i < 2; ++i) {
        const std::string p = "Seq_Frame000" + std::to_string(i) + "_";
        text += p + "FrameNumber = " + std::to_string(i + 1) + "\n";
        text += p + "ProbeToReferenceTransform = -9.273654e-01 -1.198580e-01 -3.544398e-01 -3.082373e+02 "
                    "1.606707e-02 9.336714e-01 -3.577702e-01 -1.905464e+02 -3.738119e-01 3.374785e-01 8.639288e-01 "
                    "9.434536e+02 0 0 0 1\n";
        text += p + "ProbeToReferenceTransformStatus = " + std::string(i == 0 ? "OK" : "OUT_OF_VIEW") + "\n";
        text += p + "UnfilteredTimestamp = 0\n" + p + "Timestamp = " + std::to_string(0.5 * i) + "\n";
        text += p + "ImageStatus = OK\n";
    }
    text += "ElementDataFile = LOCAL\n";
    text += std::string(8, '\x7f');  // 2 x 2 x 2 bytes of image
    igt_test::writeText(file, text);
    const auto seq = readSequence(file);
    ASSERT_EQ(seq.frames.size(), 2U);
    EXPECT_EQ(seq.headerValue("UltrasoundImageOrientation"), "MF");
    const auto& t0 = seq.frames[0].transforms.at("ProbeToReference");
    EXPECT_EQ(t0.status, PlusStatus::OK);
    EXPECT_FALSE(t0.tool_status.has_value());
    EXPECT_NEAR(t0.matrix.translation().z(), 943.4536, 1e-9);
    EXPECT_EQ(seq.frames[1].transforms.at("ProbeToReference").status, PlusStatus::MISSING);
    EXPECT_EQ(seq.frames[1].image_status, "OK");
    EXPECT_DOUBLE_EQ(seq.frames[1].timestamp_s, 0.5);
    // PLUS statuses map onto Trident statuses for replay.
    const auto f1 = toTrackingFrame(seq.frames[1], {{"probe", "ProbeToReference"}});
    EXPECT_EQ(f1.tools[0].status, ToolStatus::MISSING);
    EXPECT_FALSE(f1.tools[0].pose.has_value());
    // The same file cut inside the image data is truncated.
    igt_test::writeText(file, text.substr(0, text.size() - 3));
    try {
        readSequence(file);
        FAIL() << "a truncated image block was accepted";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("holds 5 bytes, DimSize needs 8"), std::string::npos) << e.what();
    }
}

TEST(SequenceFile, ErrorsNameTheFileAndTheLine) {
    const auto dir = igt_test::tempDir("errors");
    const auto f = dir / "bad.mha";
    const std::string name = f.string();
    const std::string frame0 = "Seq_Frame0000_Timestamp = 0\nSeq_Frame0000_AToTrackerTransform = " + kIdentity +
                               "\nSeq_Frame0000_AToTrackerTransformStatus = OK\n";
    // Header is 10 lines; frame fields start at line 11.
    EXPECT_EQ(errorOf(f, plusHeader() + "this line has no equals sign\n"),
              name + ":11: expected a \"Key = Value\" line, got \"this line has no equals sign\"");
    // A recording that was never closed: no ElementDataFile.
    EXPECT_EQ(errorOf(f, plusHeader("0 0 1") + frame0),
              name + ":13: truncated sequence file: no \"ElementDataFile\" line after the last field (was the "
                     "recording closed?)");
    // A file cut in the middle of a line.
    EXPECT_EQ(errorOf(f, plusHeader("0 0 1") + "Seq_Frame0000_Timestamp = 0\nSeq_Frame0000_AToTrackerTransform = 1 0 0"),
              name + ":12: Seq_Frame0000_AToTrackerTransform: expected 16 numbers (a row-major 4x4 matrix), got 3 values");
    EXPECT_EQ(errorOf(f, plusHeader("0 0 1") + "Seq_Frame0000_Timestamp = soon\n"),
              name + ":11: Seq_Frame0000_Timestamp: expected a number (seconds), got \"soon\"");
    EXPECT_EQ(errorOf(f, plusHeader("0 0 1") + "Seq_Frame0000_AToTrackerTransform = " + kIdentity +
                             "\nSeq_Frame0000_AToTrackerTransformStatus = OK\nElementDataFile = LOCAL\n"),
              name + ":11: frame 0: required field Seq_Frame0_Timestamp is missing");
    EXPECT_EQ(errorOf(f, plusHeader("0 0 1") + "Seq_Frame0000_Timestamp = 0\nSeq_Frame0000_AToTrackerTransform = " +
                             kIdentity + "\nElementDataFile = LOCAL\n"),
              name + ":12: frame 0: transform AToTracker has no AToTrackerTransformStatus field");
    EXPECT_EQ(errorOf(f, plusHeader("0 0 1") + "Seq_Frame0000_Timestamp = 0\nSeq_Frame0000_AToTrackerTransform = " +
                             kIdentity + "\nSeq_Frame0000_AToTrackerTransformStatus = FINE\nElementDataFile = LOCAL\n"),
              name + ":13: AToTrackerTransformStatus: expected OK, MISSING or INVALID, got \"FINE\"");
    EXPECT_EQ(errorOf(f, plusHeader("0 0 1") + "Seq_Frame0000_Timestamp = 0\nSeq_Frame0000_AToTrackerTransform = "
                                               "1 0 0 0 0 1 0 0 0 0 1 0 0 0 nan 1\nElementDataFile = LOCAL\n"),
              name + ":12: Seq_Frame0000_AToTrackerTransform: value 15 is not a finite number: \"nan\"");
    EXPECT_EQ(errorOf(f, plusHeader("0 0 1") + "Seq_Frame0000_Timestamp = 0\nSeq_Frame0000_AToTrackerTransform = "
                                               "1 0 0 0 0 1 0 0 0 0 1 0 0 0 2 1\nElementDataFile = LOCAL\n"),
              name + ":12: Seq_Frame0000_AToTrackerTransform: the last row must be 0 0 0 1");
    EXPECT_EQ(errorOf(f, plusHeader("0 0 3") + frame0 + "ElementDataFile = LOCAL\n"),
              name + ":7: DimSize gives 3 frames, the file has 1 Seq_Frame entries");
    EXPECT_EQ(errorOf(f, plusHeader("0 0 2") + frame0 +
                             "Seq_Frame0002_Timestamp = 1\nElementDataFile = LOCAL\n"),
              name + ":14: frame Seq_Frame2 follows frame 0; frame 1 is missing");
    EXPECT_EQ(errorOf(f, "NDims = 3\nDimSize = 0 0 0\nElementDataFile = LOCAL\n"),
              name + ":1: required header field ObjectType is missing");
    EXPECT_EQ(errorOf(f, "ObjectType = Image\nNDims = 3\nElementDataFile = LOCAL\n"),
              name + ":3: required header field DimSize is missing");
    EXPECT_EQ(errorOf(f, "ObjectType = Mesh\n"), name + ":1: ObjectType: expected Image, got \"Mesh\"");
    EXPECT_EQ(errorOf(f, plusHeader() + "DimSize = 1 1 1\n"), name + ":11: duplicate header field DimSize");
    EXPECT_EQ(errorOf(f, ""), name + ": the sequence file is empty");
    EXPECT_EQ(errorOf(f, plusHeader("0 0 1") + "Seq_Frame0000_Timestamp = 0\nSeq_Frame0000_CameraStatus = left:SLEEPY\n"
                                               "ElementDataFile = LOCAL\n"),
              name + ":12: Seq_Frame0000_CameraStatus: expected camera:STATUS entries (OK, BLOCKED, MISSING, DESYNC), got "
                     "\"left:SLEEPY\"");
    try {
        readSequence(dir / "absent.mha");
        FAIL();
    } catch (const ConfigError& e) {
        EXPECT_EQ(std::string(e.what()), (dir / "absent.mha").string() + ": cannot open the sequence file");
    }
}

TEST(SequenceFile, AnUnclosedRecordingIsRefusedAndAClosedEmptyOneReads) {
    const auto dir = igt_test::tempDir("unclosed");
    const auto file = dir / "crash.mha";
    {
        SequenceWriterOptions o;
        o.flush_each_frame = true;
        auto* w = new SequenceWriter(file, o);  // never closed: stands for a crash
        w->append(toSequenceFrame(igt_test::streamFrame(0), 0.0));
        std::ifstream in(file);
        std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        EXPECT_EQ(all.find("ElementDataFile"), std::string::npos);
        try {
            readSequence(file);
            FAIL() << "an unclosed recording was accepted";
        } catch (const ConfigError& e) {
            EXPECT_NE(std::string(e.what()).find("truncated sequence file"), std::string::npos) << e.what();
        }
        delete w;  // closes it
    }
    EXPECT_EQ(readSequence(file).frames.size(), 1U);
    const auto empty = dir / "empty.mha";
    { SequenceWriter w(empty); }
    const auto seq = readSequence(empty);
    EXPECT_TRUE(seq.frames.empty());
    EXPECT_EQ(seq.dim_size, (std::array<std::int64_t, 3>{0, 0, 0}));
}
