#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <string>

#include "../config_error.hpp"
#include "../text_assertions.hpp"
#include "../test_files.hpp"
#include "trident/instrument_calibration/pose_io.hpp"
#include "trident/sdk/errors.hpp"

namespace ic = trident::instrument_calibration;
using trident::test::TempDir;

namespace {

const char* kPose =
    "0 -1 0 10.5\n"
    "1 0 0 -20\n"
    "0 0 1 300.25\n"
    "0 0 0 1\n";

// The message of the ConfigError `f` throws (fails the test when it throws nothing).
using trident::test::errorOf;

using trident::test::contains;

}  // namespace

TEST(PoseIo, ReadsOneTextPose) {
    TempDir dir;
    const auto p = dir.write("a.txt", kPose);
    const auto s = ic::readPoseTextFile(p);
    EXPECT_EQ(s.source, p.string());
    Eigen::Matrix4d expected;
    expected << 0, -1, 0, 10.5, 1, 0, 0, -20, 0, 0, 1, 300.25, 0, 0, 0, 1;
    EXPECT_EQ(s.pose.matrix(), expected);
}

TEST(PoseIo, AcceptsCrlfCommentsAndBlankLines) {
    TempDir dir;
    const auto p = dir.write("a.txt", "# recorded pose\r\n\r\n1 0 0 1\r\n0 1 0 2   # y\r\n0 0 1 3\r\n0 0 0 1\r\n\r\n");
    const auto s = ic::readPoseTextFile(p);
    EXPECT_EQ(s.pose.translation(), Eigen::Vector3d(1, 2, 3));
    EXPECT_TRUE(s.pose.linear().isIdentity());
}

TEST(PoseIo, FolderInNaturalNameOrderIgnoringOtherFiles) {
    TempDir dir;
    auto pose = [](int x) {
        return "1 0 0 " + std::to_string(x) + "\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
    };
    dir.write("pose_10.txt", pose(10));
    dir.write("pose_2.txt", pose(2));
    dir.write("pose_1.TXT", pose(1));
    dir.write("README", "not a pose");
    dir.write("LICENSE", "BSD");
    const auto s = ic::readPoseFolder(dir.path());
    ASSERT_EQ(s.size(), 3u);
    EXPECT_EQ(s[0].pose.translation().x(), 1);
    EXPECT_EQ(s[1].pose.translation().x(), 2);
    EXPECT_EQ(s[2].pose.translation().x(), 10);
    EXPECT_TRUE(contains(s[2].source, "pose_10.txt"));
    EXPECT_EQ(ic::readPoses(dir.path()).size(), 3u);
    EXPECT_EQ(ic::posesOf(s).size(), 3u);
}

TEST(PoseIo, EmptyOrMissingFolder) {
    TempDir dir;
    dir.write("README", "nothing");
    EXPECT_TRUE(contains(errorOf([&] { ic::readPoseFolder(dir.path()); }), "no pose files (*.txt)"));
    EXPECT_TRUE(contains(errorOf([&] { ic::readPoseFolder(dir.path() / "absent"); }), "not found"));
    EXPECT_TRUE(contains(errorOf([&] { ic::readPoses(dir.path() / "absent.csv"); }), "not found"));
}

TEST(PoseIo, TextErrorsNameFileLineAndExpectation) {
    TempDir dir;
    struct Case {
        const char* text;
        const char* where;
        const char* what;
    };
    const Case cases[] = {
        {"1 0 0 1\n0 1 0\n0 0 1 3\n0 0 0 1\n", "bad.txt:2", "expected 4 numbers in row 2"},
        {"1 0 0 1\n0 1 0 2\n0 0 x 3\n0 0 0 1\n", "bad.txt:3", "expected a number in row 3, column 3, found 'x'"},
        {"1 0 0 1\n0 1 0 nan\n0 0 1 3\n0 0 0 1\n", "bad.txt:2", "NaN or infinite value in row 2, column 4"},
        {"1 0 0 1\n0 1 0 2\n0 0 1 3\n0 0 1 1\n", "bad.txt:4", "expected the last row of a rigid 4x4 pose to be 0 0 0 1"},
        {"1 0 0 1\n0 1 0 2\n0 0 1 3\n", "bad.txt", "found 3 rows"},
        {"1 0 0 1\n0 1 0 2\n0 0 1 3\n0 0 0 1\n1 2 3 4\n", "bad.txt:5", "found a fifth row"},
        {"1 0.1 0 1\n0 1 0 2\n0 0 1 3\n0 0 0 1\n", "bad.txt:1-4", "the rotation is not rigid: max |R^T R - I| = 0.1"},
        {"-1 0 0 1\n0 1 0 2\n0 0 1 3\n0 0 0 1\n", "bad.txt:1-4", "reflection"},
    };
    for (const auto& c : cases) {
        const auto p = dir.write("bad.txt", c.text);
        const std::string msg = errorOf([&] { ic::readPoseTextFile(p); });
        EXPECT_TRUE(contains(msg, c.where)) << c.text;
        EXPECT_TRUE(contains(msg, c.what)) << c.text;
    }
}

TEST(PoseIo, BadFileInAFolderIsNamed) {
    TempDir dir;
    dir.write("0001.txt", kPose);
    dir.write("0002.txt", "1 0 0 1\n0 1 0 2\n0 0 1 inf\n0 0 0 1\n");
    const std::string msg = errorOf([&] { ic::readPoseFolder(dir.path()); });
    EXPECT_TRUE(contains(msg, "0002.txt:3"));
    EXPECT_TRUE(contains(msg, "NaN or infinite"));
}

TEST(PoseIo, CsvWithHeaderAndComments) {
    TempDir dir;
    const auto p = dir.write("poses.csv",
                             "m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23,m30,m31,m32,m33\n"
                             "1,0,0,1, 0,1,0,2, 0,0,1,3, 0,0,0,1\n"
                             "\n"
                             "# a comment\n"
                             "0,-1,0,4, 1,0,0,5, 0,0,1,6, 0,0,0,1\n");
    const auto s = ic::readPoseCsv(p);
    ASSERT_EQ(s.size(), 2u);
    EXPECT_EQ(s[0].pose.translation(), Eigen::Vector3d(1, 2, 3));
    EXPECT_EQ(s[1].pose.translation(), Eigen::Vector3d(4, 5, 6));
    EXPECT_EQ(s[1].pose.linear()(0, 1), -1.0);
    EXPECT_EQ(s[1].source, p.string() + ":5");
    EXPECT_EQ(ic::readPoses(p).size(), 2u);
}

TEST(PoseIo, CsvWithoutHeader) {
    TempDir dir;
    const auto p = dir.write("poses.csv", "1,0,0,1,0,1,0,2,0,0,1,3,0,0,0,1\n");
    EXPECT_EQ(ic::readPoseCsv(p).size(), 1u);
}

TEST(PoseIo, CsvErrorsNameFileAndLine) {
    TempDir dir;
    {
        const auto p = dir.write("poses.csv", "1,0,0,1,0,1,0,2,0,0,1,3,0,0,0,1\n1,0,0,1,0,1,0,2,0,0,1,3,0,0,0\n");
        const std::string msg = errorOf([&] { ic::readPoseCsv(p); });
        EXPECT_TRUE(contains(msg, "poses.csv:2"));
        EXPECT_TRUE(contains(msg, "expected 16 comma-separated numbers (a 4x4 row-major pose), found 15"));
    }
    {
        const auto p = dir.write("poses.csv", "h\n1,0,0,1,0,1,0,2,0,0,1,NaN,0,0,0,1\n");
        const std::string msg = errorOf([&] { ic::readPoseCsv(p); });
        EXPECT_TRUE(contains(msg, "poses.csv:2"));
        EXPECT_TRUE(contains(msg, "NaN or infinite value in column 12"));
    }
    {
        const auto p = dir.write("poses.csv", "1,0,0,1,0,1,0,2,0,0,1,3,0,0,0,1\n1,0,0,1,0,1,0,2,0,0,1,z,0,0,0,1\n");
        const std::string msg = errorOf([&] { ic::readPoseCsv(p); });
        EXPECT_TRUE(contains(msg, "poses.csv:2"));
        EXPECT_TRUE(contains(msg, "expected a number in column 12, found 'z'"));
    }
    {
        const auto p = dir.write("poses.csv", "1,0,0,1,0,2,0,2,0,0,1,3,0,0,0,1\n");
        const std::string msg = errorOf([&] { ic::readPoseCsv(p); });
        EXPECT_TRUE(contains(msg, "poses.csv:1"));
        EXPECT_TRUE(contains(msg, "not rigid"));
    }
    {
        const auto p = dir.write("poses.csv", "a,b,c\n");
        EXPECT_TRUE(contains(errorOf([&] { ic::readPoseCsv(p); }), "no poses in the file"));
    }
}

TEST(PoseIo, OrthonormalityToleranceIsAnOption) {
    TempDir dir;
    const auto p = dir.write("a.txt", "1 0.01 0 1\n0 1 0 2\n0 0 1 3\n0 0 0 1\n");
    EXPECT_THROW(ic::readPoseTextFile(p), trident::ConfigError);
    ic::PoseReadOptions loose;
    loose.max_orthonormality_error = 0.05;
    EXPECT_NO_THROW(ic::readPoseTextFile(p, loose));
}
