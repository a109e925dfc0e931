// The OpenIGTLink server and the PLUS recorder as sinks of `trident run`; the recording as input of
// `trident calibrate pivot` (known tip of the simulated handpiece), replayed by `sequence_replay`; and a
// synthetic pointer recording as input of `trident register` (known registration).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../../unit/test_files.hpp"
#include "../cli_run.hpp"
#include "trident/igt/sequence_file.hpp"
#include "trident/igt/tracking_sequence.hpp"

using nlohmann::json;
using trident::test::run;
using trident::test::runStdout;

namespace {

const std::string kSource = TRIDENT_SOURCE_DIR;

json simulatorParams(double rate_hz) {
    return {{"rate_hz", rate_hz},
            {"realtime", true},
            {"seed", 5},
            {"noise", {{"position_mm", 0.02}, {"rotation_deg", 0.01}}},
            {"motions",
             json::array({{{"tool", "handpiece"}, {"type", "pivot"}, {"pivot", {0.0, 20.0, 900.0}}, {"cone_deg", 30},
                           {"period_s", 2}},
                          {{"tool", "reference"}, {"type", "static"}, {"position", {40.0, 80.0, 880.0}},
                           {"rotation_deg", {180, 0, 0}}}})}};
}

json tools() { return {kSource + "/resources/tools/handpiece_t.json", kSource + "/resources/tools/reference_jaw.json"}; }

Eigen::Vector3d vec(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

}  // namespace

TEST(IgtCli, RunRecordsThroughItsSinksAndPivotCalibrationReadsTheRecording) {
    trident::test::TempDir dir;
    const json site = {{"site", "sinks"},
                       {"tracker", {{"plugin", "simulated_tracker"}, {"params", simulatorParams(100)}}},
                       {"sinks", json::array({{{"plugin", "openigtlink_server"}, {"params", {{"port", 0}}}},
                                              {{"plugin", "plus_recorder"}, {"params", {{"file", "rec.mha"}}}}})},
                       {"tools", tools()},
                       {"logging", {{"dir", (dir.path() / "logs").string()}}}};
    const auto site_file = dir.write("site.json", site.dump(2));
    const auto r = runStdout("run " + site_file.string() + " --headless --duration 2.5 --json");
    ASSERT_EQ(r.code, 0) << r.out;
    std::istringstream lines(r.out);
    int with_sinks = 0;
    for (std::string line; std::getline(lines, line);) {
        const auto j = json::parse(line);
        ASSERT_TRUE(j.contains("sinks")) << line;
        EXPECT_NE(j.at("sinks").at("plus_recorder").get<std::string>().find("frames"), std::string::npos) << line;
        EXPECT_FALSE(j.at("sinks").at("openigtlink_server").get<std::string>().empty()) << line;
        ++with_sinks;
    }
    EXPECT_GE(with_sinks, 2);

    // The recorder finished its file when the shell stopped it: every frame is in it.
    const auto rec = dir.path() / "rec.mha";
    ASSERT_TRUE(std::filesystem::exists(rec));
    const auto cal = runStdout("calibrate pivot " + rec.string() + " --tool handpiece --json");
    ASSERT_EQ(cal.code, 0) << cal.out;
    const auto j = json::parse(cal.out);
    EXPECT_GT(j.at("input").at("used").get<int>(), 150);
    // The simulator pivots the handpiece about its tool file's tip (0, -25, -140) at (0, 20, 900).
    EXPECT_LT((vec(j.at("tip_offset_mm")) - Eigen::Vector3d(0.0, -25.0, -140.0)).norm(), 0.1) << cal.out;
    EXPECT_LT((vec(j.at("pivot_point_mm")) - Eigen::Vector3d(0.0, 20.0, 900.0)).norm(), 0.1) << cal.out;

    const auto no_tool = run("calibrate pivot " + rec.string());
    EXPECT_EQ(no_tool.code, 2);
    EXPECT_NE(no_tool.out.find("--tool"), std::string::npos) << no_tool.out;

    // The recording drives Trident again through the replay tracker.
    const json replay_site = {{"site", "replay"},
                              {"tracker", {{"plugin", "sequence_replay"}, {"params", {{"file", rec.string()}, {"loop", true}}}}},
                              {"tools", tools()},
                              {"logging", {{"dir", (dir.path() / "logs").string()}}}};
    const auto replay = runStdout("run " + dir.write("replay.json", replay_site.dump()).string() +
                                  " --headless --duration 1.5 --json");
    ASSERT_EQ(replay.code, 0) << replay.out;
    const auto first = json::parse(replay.out.substr(0, replay.out.find('\n')));
    for (const auto& t : first.at("tools")) EXPECT_EQ(t.at("status"), "OK") << replay.out;
}

TEST(IgtCli, RegisterFindsEachTouchInAPointerRecording) {
    trident::test::TempDir dir;
    // Four fiducials in the image; the reference frame is the image moved by a known rigid transform.
    const std::vector<Eigen::Vector3d> image = {{10, 0, 0}, {-12, 3, 1}, {0, 15, -2}, {4, -9, 8}};
    Eigen::Isometry3d ref_to_image = Eigen::Isometry3d::Identity();
    ref_to_image.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1, 0.3).normalized()).toRotationMatrix();
    ref_to_image.translation() = Eigen::Vector3d(5, -7, 12);
    std::ostringstream csv;
    for (const auto& p : image) csv << p.x() << "," << p.y() << "," << p.z() << "\n";
    const auto image_csv = dir.write("image.csv", csv.str());

    // A pointer with its tip at (0, 0, -100) rests 1 s on each fiducial (in the reference frame), moving between
    // (a touch lasts at least 0.5 s, measured by a 0.5 s stillness window: docs/igt.md section 4).
    const Eigen::Vector3d tip(0, 0, -100);
    std::vector<trident::TrackingFrame> frames;
    const auto t0 = trident::SteadyClock::now();
    int n = 0;
    auto addFrame = [&](const Eigen::Vector3d& tip_in_ref, double tilt) {
        Eigen::Isometry3d pointer = Eigen::Isometry3d::Identity();
        pointer.linear() = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
        pointer.translation() = tip_in_ref - pointer.linear() * tip;
        trident::TrackingFrame f;
        f.timestamp.time = t0 + std::chrono::milliseconds(20 * n++);
        trident::ToolPose p;
        p.name = "pointer";
        p.status = trident::ToolStatus::OK;
        p.pose = trident::RigidTransform("pointer", "tracker", pointer);  // here the tracker frame is the reference
        f.tools.push_back(p);
        frames.push_back(f);
    };
    for (std::size_t k = 0; k < image.size(); ++k) {
        const Eigen::Vector3d at = ref_to_image.inverse() * image[k];
        for (int i = 0; i < 50; ++i) addFrame(at, 0.2 + 0.005 * i);  // 1 s still, the pointer pivoting a little
        const Eigen::Vector3d next = ref_to_image.inverse() * image[(k + 1) % image.size()];
        for (int i = 1; i < 10; ++i) addFrame(at + (next - at) * (i / 10.0), 0.2);
    }
    const auto rec = dir.path() / "pointer.mha";
    {
        trident::igt::SequenceWriter writer(rec);
        for (std::size_t i = 0; i < frames.size(); ++i) writer.append(trident::igt::toSequenceFrame(frames[i], 0.02 * i));
        writer.close();
    }

    const auto r = runStdout("register --image-points " + image_csv.string() + " --tracker-points " + rec.string() +
                             " --tool pointer --tip 0,0,-100 --json");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = json::parse(r.out);
    EXPECT_EQ(j.at("touches").size(), image.size());
    const auto& m = j.at("transform").at("matrix");
    Eigen::Matrix4d got;
    for (int i = 0; i < 16; ++i) got(i / 4, i % 4) = m[static_cast<std::size_t>(i)].get<double>();
    EXPECT_LT((got - ref_to_image.matrix()).cwiseAbs().maxCoeff(), 1e-6) << r.out;
    EXPECT_LT(j.at("fre_rms_mm").get<double>(), 1e-6);

    const auto no_tip = run("register --image-points " + image_csv.string() + " --tracker-points " + rec.string() +
                            " --tool pointer");
    EXPECT_EQ(no_tip.code, 2);
    EXPECT_NE(no_tip.out.find("--tip"), std::string::npos) << no_tip.out;
}

TEST(IgtCli, RunRecordsTheRawFrameTripletsAndTrackReadsThemBack) {
    trident::test::TempDir dir;
    const json scene = {{"rate_hz", 30},
                        {"seed", 4},
                        {"motions",
                         json::array({{{"tool", "handpiece"}, {"type", "pivot"}, {"pivot", {0.0, 20.0, 900.0}},
                                       {"up", {0.0, 0.3, -1.0}}, {"cone_deg", 20}, {"period_s", 4}},
                                      {{"tool", "reference"}, {"type", "static"}, {"position", {40.0, 80.0, 880.0}},
                                       {"rotation_deg", {180, 0, 0}}}})}};
    const auto calibration = kSource + "/resources/calibration/simulated_rig.json";
    json site = {{"site", "record triplets"},
                 {"tracker", {{"plugin", "trinocular_nir_tracker"}, {"params", {{"calibration", calibration}}}}},
                 {"frame_source",
                  {{"plugin", "simulated_tracker"}, {"params", {{"realtime", true}, {"scene", scene}}}, {"record", "frames"}}},
                 {"tools", tools()},
                 {"logging", {{"dir", (dir.path() / "logs").string()}}}};
    const auto site_file = dir.write("site.json", site.dump(2));
    const auto r = run("run " + site_file.string() + " --headless --duration 1.5");
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("frame triplets recorded:"), std::string::npos) << r.out;
    int written = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir.path() / "frames")) {
        if (e.path().string().ends_with("_middle.png")) ++written;
    }
    // Every delivered set is on disk (rendering runs at a few Hz only under the sanitizers, so few sets).
    ASSERT_GE(written, 2) << r.out;
    EXPECT_NE(r.out.find("frame triplets recorded: " + std::to_string(written) + " of " + std::to_string(written) +
                         " written, 0 dropped"),
              std::string::npos)
        << r.out;

    // The recording is an input of `trident track` like any folder of triplets.
    const auto tracked = runStdout("track --calibration " + calibration + " --frames " + (dir.path() / "frames").string() +
                                   " --tool " + kSource + "/resources/tools/handpiece_t.json --tool " + kSource +
                                   "/resources/tools/reference_jaw.json --json");
    ASSERT_EQ(tracked.code, 0) << tracked.out;
    std::istringstream lines(tracked.out);
    int frames = 0, both_ok = 0;
    for (std::string line; std::getline(lines, line);) {
        const auto j = json::parse(line);
        ++frames;
        int ok = 0;
        for (const auto& t : j.at("tools")) ok += t.at("status") == "OK";
        both_ok += ok == 2;
    }
    EXPECT_EQ(frames, written);
    EXPECT_EQ(both_ok, frames);

    // Recording again into the same folder would mix two sessions: refused, naming the field.
    const auto again = run("run " + site_file.string() + " --headless --duration 1");
    EXPECT_EQ(again.code, 2) << again.out;
    EXPECT_NE(again.out.find("/frame_source/record"), std::string::npos) << again.out;
}
