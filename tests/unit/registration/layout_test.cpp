// The tube layout file, ordering detected beads against it, and the whole image-side chain:
// volume -> beads -> layout order -> registration against simulated tracker touches.
#include <gtest/gtest.h>

#include "../test_files.hpp"
#include "refused.hpp"
#include "simulated.hpp"
#include "trident/registration/beads.hpp"
#include "trident/registration/layout.hpp"
#include "trident/registration/paired.hpp"

using namespace trident;
using namespace trident::registration;
using trident::test::refusalOf;

namespace {

const char* kLayout = R"({"name": "u_tube_6", "bead_diameter_mm": 1.5,
  "beads_mm": [[-25, 0, 0], [-20, 18, 4], [-6, 30, 0], [9, 29, 5], [21, 17, -2], [26, -3, 3]]})";

std::string configErrorOf(const std::filesystem::path& p) {
    try {
        loadFiducialLayout(p);
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "<no error>";
}

DetectedBead beadAt(const Eigen::Vector3d& c) {
    DetectedBead b;
    b.center_mm = c;
    return b;
}

}  // namespace

TEST(FiducialLayout, LoadsAndNamesBadFields) {
    test::TempDir dir;
    const auto l = loadFiducialLayout(dir.write("u.json", kLayout));
    EXPECT_EQ(l.name, "u_tube_6");
    EXPECT_EQ(l.bead_diameter_mm, 1.5);
    ASSERT_EQ(l.beads_mm.size(), 6u);
    EXPECT_EQ(l.beads_mm[3], Eigen::Vector3d(9, 29, 5));
    auto e = configErrorOf(dir.write("a.json", R"({"name": "x", "bead_diameter_mm": 1.5, "beads_mm": [[0,0,0],[1,0,0]]})"));
    EXPECT_NE(e.find("a.json"), std::string::npos) << e;
    EXPECT_NE(e.find("/beads_mm"), std::string::npos) << e;
    EXPECT_NE(e.find("at least 3"), std::string::npos) << e;
    e = configErrorOf(dir.write("b.json", R"({"name": "x", "bead_diameter_mm": 1.5, "beads_mm": [[0,0,0],[10,0,0],[20,0,0]]})"));
    EXPECT_NE(e.find("collinear"), std::string::npos) << e;
    e = configErrorOf(dir.write("c.json", R"({"name": "x", "beads_mm": [[0,0,0],[10,0,0],[0,10,0]], "colour": 1})"));
    EXPECT_NE(e.find("c.json"), std::string::npos) << e;
    e = configErrorOf(dir.write("d.json", R"({"name": "x", "bead_diameter_mm": 1.5, "beads_mm": [[0,0],[10,0,0],[0,10,0]]})"));
    EXPECT_NE(e.find("/beads_mm/0"), std::string::npos) << e;
}

TEST(FiducialLayout, OrdersShuffledBeadsWithAFalseDetection) {
    std::mt19937 rng(51);
    test::TempDir dir;
    const auto layout = loadFiducialLayout(dir.write("u.json", kLayout));
    const Eigen::Isometry3d tube_to_image = test::randomRigid(rng);
    const std::vector<int> order = {4, 0, 5, 2, 1, 3};  // detected position of each layout bead
    std::vector<DetectedBead> beads(7);
    for (std::size_t i = 0; i < 6; ++i) {
        beads[static_cast<std::size_t>(order[i])] = beadAt(tube_to_image * layout.beads_mm[i] + test::noise3(rng, 0.05));
    }
    beads[6] = beadAt(tube_to_image * Eigen::Vector3d(0, 10, 12));  // a stray bright speck passing the filters
    const auto o = orderBeads(beads, layout);
    EXPECT_EQ(o.detected_index, order);
    ASSERT_EQ(o.centers_mm.size(), 6u);
    for (std::size_t i = 0; i < 6; ++i) EXPECT_LT((o.centers_mm[i] - tube_to_image * layout.beads_mm[i]).norm(), 0.3);
    EXPECT_LT(o.fit_rms_mm, 0.15);
    ASSERT_EQ(o.warnings.size(), 1u);
    EXPECT_NE(o.warnings[0].find("detected bead 7"), std::string::npos) << o.warnings[0];
}

TEST(FiducialLayout, RefusesMissingBeadsAndSymmetricLayouts) {
    std::mt19937 rng(52);
    test::TempDir dir;
    const auto layout = loadFiducialLayout(dir.write("u.json", kLayout));
    std::vector<DetectedBead> beads;
    for (std::size_t i = 0; i < 6; ++i) beads.push_back(beadAt(layout.beads_mm[i]));
    beads[2] = beadAt(Eigen::Vector3d(60, 60, 60));  // bead 3 not found, something else instead
    auto e = refusalOf([&] { orderBeads(beads, layout); });
    EXPECT_EQ(e.reason(), RefusalReason::NO_CORRESPONDENCE);
    EXPECT_NE(std::string(e.what()).find("layout bead(s) 3"), std::string::npos) << e.what();
    beads.pop_back();
    e = refusalOf([&] { orderBeads(beads, layout); });
    EXPECT_NE(std::string(e.what()).find("5 beads detected"), std::string::npos) << e.what();

    const FiducialLayout square{"square", 1.5, {{0, 0, 0}, {20, 0, 0}, {20, 20, 0}, {0, 20, 0}}};
    std::vector<DetectedBead> sq;
    for (const auto& p : square.beads_mm) sq.push_back(beadAt(p));
    e = refusalOf([&] { orderBeads(sq, square); });
    EXPECT_EQ(e.reason(), RefusalReason::AMBIGUOUS);
}

TEST(FiducialLayout, VolumeToRegistrationAgainstTheTruth) {
    // The tube sits in the image; the tracker touches its beads relative to the reference template.
    std::mt19937 rng(53);
    test::TempDir dir;
    const auto layout = loadFiducialLayout(dir.write("u.json", kLayout));
    Eigen::Isometry3d tube_to_image = Eigen::Isometry3d::Identity();
    tube_to_image.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 0.1, 1).normalized()));
    tube_to_image.pretranslate(Eigen::Vector3d(32, 22, 20));  // into the middle of the volume
    std::vector<test::VolumeObject> objects;
    std::vector<Eigen::Vector3d> truth;
    for (const auto& b : layout.beads_mm) {
        truth.push_back(tube_to_image * b);
        objects.push_back(test::ball(truth.back(), 1.5));
    }
    objects.push_back(test::box(Eigen::Vector3d(20, 30, 8), Eigen::Vector3d(44, 36, 12), 1500));  // bone below the tube
    // A coarse 0.4 mm grid keeps the test volume small (160 x 160 x 100 voxels).
    const auto vol = test::renderVolume({160, 160, 100}, Eigen::Vector3d::Constant(0.4), Eigen::Vector3d::Zero(),
                                        Eigen::Matrix3d::Identity(), objects, 0.0, 20.0, rng, 3);
    const auto det = detectBeads(vol);
    ASSERT_EQ(det.beads.size(), 6u) << ::testing::PrintToString(det.rejected);
    const auto ordered = orderBeads(det.beads, layout);
    for (std::size_t i = 0; i < 6; ++i) EXPECT_LT((ordered.centers_mm[i] - truth[i]).norm(), 0.1);

    const Eigen::Isometry3d ref_to_image = test::randomRigid(rng, 60);
    std::vector<Eigen::Vector3d> touches;
    for (const auto& t : truth) touches.push_back(ref_to_image.inverse() * t + test::noise3(rng, 0.15));
    PairedOptions o;
    o.fle_mm = 0.2;
    const Eigen::Vector3d site(30, 45, 5);
    const auto r = registerPoints(ordered.centers_mm, touches, {site}, o);
    const double tre = (r.moving_to_fixed.applyToPoint(ref_to_image.inverse() * site) - site).norm();
    EXPECT_LT(tre, 4 * r.predicted_tre_mm[0]) << "TRE " << tre << " predicted " << r.predicted_tre_mm[0];
    EXPECT_TRUE(r.outliers.empty()) << ::testing::PrintToString(r.warnings);
}
