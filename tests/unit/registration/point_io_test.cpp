// CSV point lists: header, comments, CRLF; bad lines named by file:line.
#include <gtest/gtest.h>

#include "../test_files.hpp"
#include "trident/registration/point_io.hpp"
#include "trident/sdk/errors.hpp"

using namespace trident;
using namespace trident::registration;

namespace {

std::string errorOf(const std::filesystem::path& p) {
    try {
        readPointsCsv(p);
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "<no error>";
}

}  // namespace

TEST(PointCsv, ReadsPointsWithHeaderCommentsAndCrlf) {
    test::TempDir dir;
    const auto p = dir.write("a.csv", "x,y,z\r\n# image fiducials\r\n1, 2, 3\r\n\r\n-4.5,+5,6e1 # bead 2\r\n");
    const auto pts = readPointsCsv(p);
    ASSERT_EQ(pts.size(), 2u);
    EXPECT_EQ(pts[0], Eigen::Vector3d(1, 2, 3));
    EXPECT_EQ(pts[1], Eigen::Vector3d(-4.5, 5, 60));
}

TEST(PointCsv, NamesTheFileAndLineOfABadLine) {
    test::TempDir dir;
    auto e = errorOf(dir.write("b.csv", "1,2,3\n4,5\n"));
    EXPECT_NE(e.find("b.csv:2"), std::string::npos) << e;
    EXPECT_NE(e.find("found 2 fields"), std::string::npos) << e;
    e = errorOf(dir.write("c.csv", "x,y,z\n1,2,3\n4,five,6\n"));
    EXPECT_NE(e.find("c.csv:3"), std::string::npos) << e;
    EXPECT_NE(e.find("'five'"), std::string::npos) << e;
    e = errorOf(dir.write("d.csv", "1,2,nan\n"));
    EXPECT_NE(e.find("d.csv:1"), std::string::npos) << e;
    e = errorOf(dir.write("e.csv", "# nothing\n"));
    EXPECT_NE(e.find("no points"), std::string::npos) << e;
    e = errorOf(dir.path() / "missing.csv");
    EXPECT_NE(e.find("not found"), std::string::npos) << e;
    EXPECT_EQ(parsePoint(" 1,-2,3.5 ", "--target 1"), Eigen::Vector3d(1, -2, 3.5));
    EXPECT_THROW(parsePoint("1;2;3", "--target 1"), ConfigError);
}
