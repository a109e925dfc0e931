// trident case + trident run --case: a case driven from the command line, navigated live with the pose-level
// simulator. The handpiece pivots about a point whose position in the reference frame is known, so the
// guidance must put the drill tip on the planned entry.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../../unit/test_files.hpp"
#include "../cli_run.hpp"
#include "trident/igt/sequence_file.hpp"

using nlohmann::json;
using trident::test::run;
using trident::test::runStdout;

namespace {

// Reference static at (40, 80, 880) without rotation; the handpiece tip pivots at (0, 20, 900).
const Eigen::Vector3d kReference(40.0, 80.0, 880.0);
const Eigen::Vector3d kPivot(0.0, 20.0, 900.0);

json arr(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
const json kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

struct CaseFixture {
    trident::test::TempDir dir;
    std::filesystem::path site, plan, instrument, registration, image, case_dir;
    Eigen::Vector3d entry;

    CaseFixture() {
        const std::string src = TRIDENT_SOURCE_DIR;
        json s = {{"site", "case navigation test"},
                  {"tracker",
                   {{"plugin", "simulated_tracker"},
                    {"params",
                     {{"rate_hz", 60},
                      {"realtime", true},
                      {"seed", 3},
                      {"noise", {{"position_mm", 0.01}, {"rotation_deg", 0.005}}},
                      {"motions",
                       json::array({{{"tool", "handpiece"}, {"type", "pivot"}, {"pivot", arr(kPivot)},
                                     {"cone_deg", 20}, {"period_s", 3}},
                                    {{"tool", "reference"}, {"type", "static"}, {"position", arr(kReference)},
                                     {"rotation_deg", {0, 0, 0}}}})}}}}},
                  {"tools", {src + "/resources/tools/handpiece_t.json", src + "/resources/tools/reference_jaw.json"}},
                  {"logging", {{"dir", (dir.path() / "logs").string()}}},
                  {"safety", {{"stale_after_ms", 250}}}};
        site = dir.write("site.json", s.dump(2));
        entry = kPivot - kReference;  // the pivot in the reference frame = the image frame (identity registration)
        const Eigen::Vector3d apex = entry + 8.0 * Eigen::Vector3d(0.0, 0.17, -0.985).normalized();
        plan = dir.write("plan.json", json{{"series_uid", "1.2.3.4"},
                                           {"implant", {{"system", "GBL"}, {"id", "GBL-3.3x8"},
                                                        {"diameter_mm", 3.3}, {"length_mm", 8.0}}},
                                           {"entry_mm", arr(entry)},
                                           {"apex_mm", arr(apex)}}
                                          .dump(2));
        instrument = dir.write("instrument.json", json{{"name", "handpiece-A"},
                                                       {"tool", "handpiece"},
                                                       {"tip_mm", {0.0, -25.0, -140.0}},
                                                       {"axis", {0.0, 0.17, -0.985}},
                                                       {"drill_model_to_tool", kIdentity},
                                                       {"drill_lengths_mm", json::array()}}
                                                      .dump(2));
        registration = dir.write(
            "registration.json",
            json{{"transform", {{"from", "reference"}, {"to", "image"}, {"matrix", kIdentity}}}, {"fre_rms_mm", 0.05}}
                .dump(2));
        image = dir.write("image.json", json{{"series", json::array({{{"series_uid", "1.2.3.4"}}})}}.dump(2));
        case_dir = dir.path() / "case";
    }
    std::string record(const std::string& step, const std::filesystem::path& file) const {
        return "case record " + case_dir.string() + " " + step + " " + file.string();
    }
};

json caseStatus(const std::filesystem::path& case_dir) {
    const auto r = runStdout("case status " + case_dir.string() + " --json");
    EXPECT_EQ(r.code, 0) << r.out;
    return json::parse(r.out);
}

std::string stateOf(const json& st, const std::string& step) {
    for (const auto& s : st.at("steps")) {
        if (s.at("step") == step) return s.at("state");
    }
    return "?";
}

}  // namespace

TEST(CaseCli, StepsRecordInOrderAndRedoingOneInvalidatesItsDependants) {
    CaseFixture f;
    auto st = caseStatus(f.case_dir);
    EXPECT_EQ(st.at("next"), "load_image");
    EXPECT_EQ(stateOf(st, "plan"), "waiting");

    const auto refused = run(f.record("plan", f.plan));
    EXPECT_EQ(refused.code, 2) << refused.out;
    EXPECT_NE(refused.out.find("load_image"), std::string::npos) << refused.out;

    ASSERT_EQ(run(f.record("load_image", f.image)).code, 0);
    ASSERT_EQ(run(f.record("plan", f.plan)).code, 0);
    ASSERT_EQ(run(f.record("calibrate_instrument", f.instrument)).code, 0);
    ASSERT_EQ(run(f.record("register", f.registration)).code, 0);
    st = caseStatus(f.case_dir);
    EXPECT_EQ(st.at("next"), "navigate");

    // Re-planning leaves the instrument calibration and the registration as they were.
    const auto redo = run(f.record("plan", f.plan));
    ASSERT_EQ(redo.code, 0) << redo.out;
    st = caseStatus(f.case_dir);
    EXPECT_EQ(stateOf(st, "plan"), "done");
    EXPECT_EQ(stateOf(st, "calibrate_instrument"), "done");
}

TEST(CaseCli, BadStepResultsNameTheFileAndField) {
    CaseFixture f;
    ASSERT_EQ(run(f.record("load_image", f.image)).code, 0);
    ASSERT_EQ(run(f.record("plan", f.plan)).code, 0);
    const auto bad_reg = f.dir.write(
        "bad_reg.json", json{{"transform", {{"from", "tracker"}, {"to", "image"}, {"matrix", kIdentity}}},
                             {"fre_rms_mm", 0.1}}
                            .dump());
    auto r = run(f.record("calibrate_instrument", f.instrument));
    ASSERT_EQ(r.code, 0) << r.out;
    r = run(f.record("register", bad_reg));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("bad_reg.json: /transform/from"), std::string::npos) << r.out;
    // A refused registration (`trident register --json` with "accepted": false) is never recorded, and
    // neither is one beyond its own FRE limit.
    const auto refused = f.dir.write(
        "refused.json", json{{"accepted", false}, {"reason", "poor_fit"}, {"message", "the fit is beyond the site's limits"},
                             {"transform", {{"from", "reference"}, {"to", "image"}, {"matrix", kIdentity}}},
                             {"fre_rms_mm", 3.0}}
                            .dump());
    r = run(f.record("register", refused));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("refused.json: /accepted: a refused registration is never recorded"), std::string::npos) << r.out;
    const auto beyond = f.dir.write(
        "beyond.json", json{{"transform", {{"from", "reference"}, {"to", "image"}, {"matrix", kIdentity}}},
                            {"fre_rms_mm", 1.4}, {"parameters", {{"max_fre_mm", 1.0}}}}
                           .dump());
    r = run(f.record("register", beyond));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("beyond.json: /fre_rms_mm"), std::string::npos) << r.out;
    EXPECT_EQ(stateOf(caseStatus(f.case_dir), "register"), "available");
    const auto bad_instrument = f.dir.write("bad_instrument.json", json{{"name", "x"}, {"tool", "handpiece"}}.dump());
    r = run(f.record("calibrate_instrument", bad_instrument));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("bad_instrument.json"), std::string::npos) << r.out;
    r = run(f.record("drill", f.instrument));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("expected one of load_image"), std::string::npos) << r.out;
    // Navigating a case without its registration is refused before anything starts.
    r = run("run " + f.site.string() + " --headless --duration 1 --case " + f.case_dir.string());
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("register"), std::string::npos) << r.out;
}

TEST(CaseCli, RunNavigatesTheCaseLiveAndItsLogReplaysExactly) {
    CaseFixture f;
    for (const auto& [step, file] : {std::pair{"load_image", f.image}, std::pair{"plan", f.plan},
                                     std::pair{"calibrate_instrument", f.instrument},
                                     std::pair{"register", f.registration}}) {
        ASSERT_EQ(run(f.record(step, file)).code, 0) << step;
    }
    const auto r = runStdout("run " + f.site.string() + " --headless --duration 2.5 --json --case " + f.case_dir.string());
    ASSERT_EQ(r.code, 0) << r.out;
    std::istringstream lines(r.out);
    int guided = 0;
    for (std::string line; std::getline(lines, line);) {
        const auto j = json::parse(line);
        ASSERT_TRUE(j.contains("guidance")) << line;
        const auto& g = j.at("guidance");
        ASSERT_EQ(g.at("state"), "VALID") << line;
        // The tip sits on the pivot = the planned entry; only the simulated noise separates them.
        EXPECT_LT(g.at("entry_distance_mm").get<double>(), 0.1) << line;
        EXPECT_NEAR(g.at("depth_to_apex_mm").get<double>(), 8.0, 0.1) << line;
        ++guided;
    }
    EXPECT_GE(guided, 2);

    const auto st = caseStatus(f.case_dir);
    EXPECT_EQ(stateOf(st, "navigate"), "done");
    EXPECT_EQ(st.at("next"), "verify");
    std::ifstream in(f.case_dir / "navigate.json");
    const auto nav = json::parse(in);
    EXPECT_GT(nav.at("frames").get<int>(), 60);
    EXPECT_EQ(nav.at("valid_frames"), nav.at("frames"));
    {  // the site's stale limit reached the navigator
        std::ifstream log(nav.at("session_log").get<std::string>());
        std::string header;
        ASSERT_TRUE(std::getline(log, header));
        EXPECT_EQ(json::parse(header).at("options").at("stale_after_ms"), 250.0) << header;
    }
    const auto replay = runStdout("replay " + nav.at("session_log").get<std::string>() + " --json");
    ASSERT_EQ(replay.code, 0) << replay.out;
    const auto rj = json::parse(replay.out);
    EXPECT_EQ(rj.at("mismatches"), 0);
    EXPECT_EQ(rj.at("frames"), nav.at("frames"));

    // A new registration makes the navigation no longer valid: it must be redone.
    ASSERT_EQ(run(f.record("register", f.registration)).code, 0);
    EXPECT_EQ(stateOf(caseStatus(f.case_dir), "navigate"), "available");
}

// The case's instrument reaches navigation through the site's instrument_model plugin: a site whose plugin
// expects another tool refuses the case, naming its field.
TEST(CaseCli, RunLoadsTheInstrumentThroughTheSitesInstrumentModelPlugin) {
    CaseFixture f;
    for (const auto& [step, file] : {std::pair{"load_image", f.image}, std::pair{"plan", f.plan},
                                     std::pair{"calibrate_instrument", f.instrument},
                                     std::pair{"register", f.registration}}) {
        ASSERT_EQ(run(f.record(step, file)).code, 0) << step;
    }
    std::ifstream in(f.site);
    json s = json::parse(in);
    s["instrument_model"] = {{"plugin", "instrument_file"}, {"params", {{"tool", "reference"}}}};
    const auto site = f.dir.write("site_reference_instrument.json", s.dump(2));
    const auto r = run("run " + site.string() + " --headless --duration 1 --case " + f.case_dir.string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("this site's instrument_model expects 'reference'"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("/instrument_model/params/tool"), std::string::npos) << r.out;
}

// A full disk while navigating: the case (with its session log) and a PLUS recording on a 192 KiB tmpfs in a
// private mount namespace. Tracking and guidance go on, both failures are alarms that say where the file
// stopped, and what was written before is complete and readable.
TEST(CaseCli, AFullDiskIsAnAlarmAndWhatWasWrittenStaysReadable) {
    if (std::system("unshare -rm true > /dev/null 2>&1") != 0) {
        GTEST_SKIP() << "no mount namespace here (unshare -rm refused): the full-disk case is not run";
    }
    CaseFixture f;
    for (const auto& [step, file] : {std::pair{"load_image", f.image}, std::pair{"plan", f.plan},
                                     std::pair{"calibrate_instrument", f.instrument},
                                     std::pair{"register", f.registration}}) {
        ASSERT_EQ(run(f.record(step, file)).code, 0) << step;
    }
    const auto full = f.dir.path() / "full";  // the tmpfs mount point
    const auto out = f.dir.path() / "out";    // what is copied off the tmpfs before the namespace ends
    std::filesystem::create_directories(full);
    std::filesystem::create_directories(out);
    std::ifstream in(f.site);
    json s = json::parse(in);
    s["sinks"] = json::array({{{"plugin", "plus_recorder"}, {"params", {{"file", (full / "recording.mha").string()}}}}});
    const auto site = f.dir.write("site_full.json", s.dump(2));
    const std::string script =
        "mount -t tmpfs -o size=192k tmpfs " + full.string() + " && cp -a " + f.case_dir.string() + " " +
        (full / "case").string() + " && " + TRIDENT_BIN + " run " + site.string() +
        " --headless --json --duration 6 --case " + (full / "case").string() + " > " + (out / "status.jsonl").string() +
        " 2> " + (out / "stderr.txt").string() + "; echo $? > " + (out / "rc").string() + "; cp -a " +
        full.string() + "/. " + (out / "full").string() + "/";
    ASSERT_EQ(std::system(("mkdir -p " + (out / "full").string() + " && unshare -rm sh -c '" + script + "'").c_str()), 0);

    const auto text = [](const std::filesystem::path& p) {
        std::ifstream i(p);
        std::stringstream ss;
        ss << i.rdbuf();
        return ss.str();
    };
    const std::string err = text(out / "stderr.txt");
    // Both alarms, each saying where its file stopped.
    EXPECT_NE(err.find("session log stopped after "), std::string::npos) << err;
    EXPECT_NE(err.find("recording stopped at frame "), std::string::npos) << err;
    EXPECT_NE(err.find("complete frames before, readable"), std::string::npos) << err;

    // Guidance went on to the end of the run.
    std::istringstream lines(text(out / "status.jsonl"));
    std::vector<json> status;
    for (std::string line; std::getline(lines, line);) status.push_back(json::parse(line));
    ASSERT_GE(status.size(), 5u) << text(out / "status.jsonl");
    for (const auto& st : status) EXPECT_EQ(st.at("guidance").at("state"), "VALID") << st.dump();

    // The session log: complete lines only; it replays.
    std::filesystem::path log;
    for (const auto& e : std::filesystem::directory_iterator(out / "full" / "case")) {
        if (e.path().extension() == ".jsonl") log = e.path();
    }
    ASSERT_FALSE(log.empty()) << "no session log in the case";
    const std::string log_text = text(log);
    ASSERT_FALSE(log_text.empty());
    EXPECT_EQ(log_text.back(), '\n') << "the session log ends with an incomplete line";
    const auto replay = runStdout("replay " + log.string() + " --json");
    EXPECT_EQ(replay.code, 0) << replay.out;

    // The recording: finished, readable, with the frames it says it kept.
    const auto sequence = trident::igt::readSequence(out / "full" / "recording.mha");
    EXPECT_GT(sequence.frames.size(), 10u);
    EXPECT_EQ(sequence.dim_size[2], static_cast<std::int64_t>(sequence.frames.size()));
}
