// The implant library file.
#include <gtest/gtest.h>

#include <set>

#include "../config_error.hpp"
#include "../test_files.hpp"
#include "trident/planning/implant_library.hpp"
#include "trident/sdk/errors.hpp"

namespace pl = trident::planning;

namespace {

using trident::test::errorOf;

}  // namespace

TEST(ImplantLibrary, TheBundledLibraryHasTheGenericBoneLevelGrid) {
    const auto lib = pl::loadImplantLibrary(std::filesystem::path(TRIDENT_SOURCE_DIR) / "resources/implants/library.json");
    std::set<std::pair<double, double>> sizes;
    for (const auto& e : lib) {
        sizes.insert({e.spec.diameter_mm, e.spec.length_mm});
        EXPECT_FALSE(e.spec.system.empty());
        EXPECT_FALSE(e.line.empty());
        EXPECT_GE(e.platform_mm, e.spec.diameter_mm - 1e-9);
    }
    for (const double d : {3.3, 4.1, 4.8})
        for (const double l : {8.0, 10.0, 12.0}) EXPECT_TRUE(sizes.count({d, l})) << d << " x " << l;
    const auto& e = pl::findImplant(lib, "GBL-4.1x10");
    EXPECT_DOUBLE_EQ(e.spec.diameter_mm, 4.1);
    EXPECT_DOUBLE_EQ(e.spec.length_mm, 10.0);
    const auto msg = errorOf([&] { pl::findImplant(lib, "XYZ-9"); });
    EXPECT_NE(msg.find("unknown implant 'XYZ-9'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("GBL-3.3x8"), std::string::npos) << msg;
}

TEST(ImplantLibrary, DefaultPathFindsTheSourceTreeLibraryInABuildTree) {
    const auto p = pl::defaultImplantLibraryPath();
    EXPECT_TRUE(std::filesystem::is_regular_file(p)) << p;
    EXPECT_EQ(pl::loadImplantLibrary(p).size(),
              pl::loadImplantLibrary(std::filesystem::path(TRIDENT_SOURCE_DIR) / "resources/implants/library.json").size());
}

TEST(ImplantLibrary, BadFilesNameTheFieldAndWhatWasExpected) {
    trident::test::TempDir dir;
    const std::string ok = R"({"id": "A", "system": "S", "line": "l", "diameter_mm": 4, "length_mm": 10, "platform_mm": 4})";
    auto f = dir.write("dup.json", R"({"implants": [)" + ok + "," + ok + "]}");
    auto msg = errorOf([&] { pl::loadImplantLibrary(f); });
    EXPECT_NE(msg.find("dup.json: /implants/1/id: duplicate implant id 'A'"), std::string::npos) << msg;
    f = dir.write("neg.json",
                  R"({"implants": [{"id": "A", "system": "S", "line": "l", "diameter_mm": -4, "length_mm": 10, "platform_mm": 4}]})");
    msg = errorOf([&] { pl::loadImplantLibrary(f); });
    EXPECT_NE(msg.find("neg.json: /implants/0/diameter_mm: expected a number in [1, 10]"), std::string::npos) << msg;
    f = dir.write("key.json", R"({"implants": [], "vendor": "x"})");
    msg = errorOf([&] { pl::loadImplantLibrary(f); });
    EXPECT_NE(msg.find("key.json: /vendor: unknown key"), std::string::npos) << msg;
    f = dir.write("empty.json", R"({"implants": []})");
    msg = errorOf([&] { pl::loadImplantLibrary(f); });
    EXPECT_NE(msg.find("empty.json: /implants: expected at least one implant"), std::string::npos) << msg;
    msg = errorOf([&] { pl::loadImplantLibrary(dir.path() / "none.json"); });
    EXPECT_NE(msg.find("file not found"), std::string::npos) << msg;
}
