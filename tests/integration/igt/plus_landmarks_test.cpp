// Touch detection on a real pointer recording from another IGT system: PLUS Toolkit's
// EightLandmarkPointsTrackedForPhantomRegistration.igs.mha (a stylus and a reference tracked at
// 15 Hz; the stylus rests, touches eight landmarks of the fCal 2.0 phantom while wobbling in each
// divot, and rests again). The touches found, paired with the phantom's landmarks by their mutual
// distances, must reproduce PLUS's own landmark registration (PhantomToReference from its test
// baseline) within 0.5 mm at every landmark. Data: tests/data/plus-landmarks/README.md.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "../../unit/test_files.hpp"
#include "../cli_run.hpp"
#include "trident/igt/touch_detector.hpp"
#include "trident/igt/tracking_sequence.hpp"
#include "trident/registration/paired.hpp"

using namespace trident;
using namespace trident::igt;

namespace {

const std::filesystem::path kData = std::filesystem::path(TRIDENT_SOURCE_DIR) / "tests/data/plus-landmarks";

std::string readText(const std::filesystem::path& f) {
    std::ifstream in(f);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

std::vector<double> numbers(const std::string& text) {
    std::istringstream in(text);
    std::vector<double> v;
    for (double x; in >> x;) v.push_back(x);
    return v;
}

// The value of attribute `name` in the XML tag `tag` ("" when absent). Plain string search:
// std::regex trips GCC 12's -Wmaybe-uninitialized under the sanitizers.
std::string attribute(const std::string& tag, const std::string& name) {
    const std::string key = " " + name + "=\"";
    std::size_t at = tag.find(key);
    if (at == std::string::npos) {
        at = tag.find("\n" + name + "=\"");
        if (at == std::string::npos) at = tag.find("\t" + name + "=\"");
        if (at == std::string::npos) return "";
    }
    const std::size_t begin = at + key.size();
    return tag.substr(begin, tag.find('"', begin) - begin);
}

// Every <element .../> of `xml`, as its text.
std::vector<std::string> tags(const std::string& xml, const std::string& element) {
    std::vector<std::string> out;
    const std::string open = "<" + element;
    for (std::size_t at = xml.find(open); at != std::string::npos; at = xml.find(open, at + 1)) {
        const char next = xml[at + open.size()];
        if (next != ' ' && next != '\n' && next != '\t' && next != '\r') continue;  // <Landmarks> is not <Landmark
        out.push_back(xml.substr(at, xml.find('>', at) - at + 1));
    }
    return out;
}

// <Transform From="FROM" To="TO" Matrix="16 numbers" .../> of a PLUS configuration file.
Eigen::Isometry3d plusTransform(const std::string& xml, const std::string& from, const std::string& to) {
    for (const auto& tag : tags(xml, "Transform")) {
        if (attribute(tag, "From") != from || attribute(tag, "To") != to) continue;
        const auto v = numbers(attribute(tag, "Matrix"));
        if (v.size() != 16) throw std::runtime_error(from + "To" + to + ": not 16 numbers");
        Eigen::Matrix4d M;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) M(r, c) = v[static_cast<std::size_t>(4 * r + c)];
        Eigen::Isometry3d T;
        T.matrix() = M;
        return T;
    }
    throw std::runtime_error("no " + from + "To" + to + " transform");
}

// <Landmark Name="#k" Position="x y z"/> of the phantom definition, in file order.
std::vector<Eigen::Vector3d> plusLandmarks(const std::string& xml) {
    const auto begin = xml.find("<Landmarks>");
    const auto landmarks = xml.substr(begin, xml.find("</Landmarks>") - begin);
    std::vector<Eigen::Vector3d> out;
    for (const auto& tag : tags(landmarks, "Landmark")) {
        const auto v = numbers(attribute(tag, "Position"));
        out.emplace_back(v.at(0), v.at(1), v.at(2));
    }
    return out;
}

struct Fit {
    Eigen::Isometry3d phantom_to_reference;
    registration::PairedResult result;
};

// The product's registration (order-free, outliers excluded, default limits) of the landmarks
// (fixed: phantom frame) and every touch found (moving: reference frame, rests included).
Fit registerTouches(const std::vector<Eigen::Vector3d>& landmarks, const std::vector<Touch>& touches) {
    std::vector<Eigen::Vector3d> points;
    for (const auto& t : touches) points.push_back(t.point);
    registration::PairedOptions o;
    o.fle_mm = 0.5;  // PLUS's stylus calibration error (0.46 mm) dominates the touch error
    Fit f;
    f.result = registration::registerPoints(landmarks, points, {}, o, "phantom", "reference");
    f.phantom_to_reference = f.result.moving_to_fixed.matrix().inverse();
    return f;
}

struct PlusCase {
    std::vector<Eigen::Vector3d> landmarks;  // phantom frame, #1..#8
    Eigen::Vector3d tip;                     // StylusTipToStylus translation, Stylus frame
    Eigen::Isometry3d plus_phantom_to_reference;
    ToolPoseRecording recording;
};

PlusCase loadCase() {
    PlusCase c;
    const auto config = readText(kData / "PlusDeviceSet_fCal_Sim_RecordPhantomLandmarks.xml");
    const auto baseline = readText(kData / "PhantomRegistrationLandmarkDetection.results.xml");
    c.landmarks = plusLandmarks(config);
    // PLUS's test reads the stylus calibration from the device set (the baseline file keeps an
    // older one, unused).
    c.tip = plusTransform(config, "StylusTip", "Stylus").translation();
    c.plus_phantom_to_reference = plusTransform(baseline, "Phantom", "Reference");
    ToolPoseOptions po;
    po.reference = "Reference";
    c.recording = readToolPoses(kData / "EightLandmarkPointsTrackedForPhantomRegistration.igs.mha", "Stylus", po);
    return c;
}

// |T_ours L - T_plus L| at every landmark L.
std::vector<double> landmarkDifferences(const PlusCase& c, const Eigen::Isometry3d& ours) {
    std::vector<double> d;
    for (const auto& l : c.landmarks) d.push_back((ours * l - c.plus_phantom_to_reference * l).norm());
    return d;
}

}  // namespace

TEST(PlusLandmarks, TouchesOfARealRecordingReproducePlusRegistration) {
    const PlusCase c = loadCase();
    ASSERT_EQ(c.landmarks.size(), 8U);
    EXPECT_NEAR(c.tip.x(), 108.565, 1e-9);
    EXPECT_EQ(c.recording.samples.size(), 1000U);
    EXPECT_EQ(c.recording.transform_name, "StylusToTracker + ReferenceToTracker");

    const auto det = detectTouches(c.recording, c.tip);
    std::printf("PLUS recording: %zu frames, %.1f s; jitter %.3f mm (lower quartile of %zu window RMS), tolerance "
                "%.3f mm; %zu touches (%zu taken)\n",
                c.recording.samples.size(), c.recording.timestamps_s.back() - c.recording.timestamps_s.front(),
                det.jitter_mm, det.windows, det.tolerance_mm, det.touches.size(), det.taken.size());
    for (const auto& t : det.touches) {
        std::printf("  touch at (%8.3f %8.3f %8.3f) mm, %3zu frames, rms %.3f mm, %7.3f-%7.3f s, merged %zu, %s\n",
                    t.point.x(), t.point.y(), t.point.z(), t.frames, t.rms_mm, t.begin_s, t.end_s, t.merged,
                    t.source.substr(t.source.rfind('/') + 1).c_str());
    }
    // The recording: a rest, the eight landmarks in order (each ~5 s, the handle swinging tens of mm
    // while the tip stays in its divot), a rest. The jitter is that of the wobbling tip.
    EXPECT_GT(det.jitter_mm, 0.05);
    EXPECT_LT(det.jitter_mm, 0.3);
    ASSERT_EQ(det.touches.size(), 10U);
    for (std::size_t k = 1; k <= 8; ++k) {
        EXPECT_GE(det.touches[k].end_s - det.touches[k].begin_s, 4.0) << "landmark touch " << k;
        EXPECT_EQ(det.touches[k].merged, 1U);
    }

    const Fit fit = registerTouches(c.landmarks, det.touches);
    EXPECT_EQ(fit.result.used.size(), 8U);
    EXPECT_TRUE(fit.result.outliers.empty());
    EXPECT_EQ(fit.result.extra_moving, (std::vector<int>{0, 9}));  // the rests, found and left out
    for (std::size_t i = 0; i < 8; ++i) {
        // PLUS pairs its landmarks in the order touched.
        EXPECT_EQ(fit.result.correspondence[i], static_cast<int>(i + 1)) << "landmark #" << i + 1;
    }
    const auto diff = landmarkDifferences(c, fit.phantom_to_reference);
    double worst = 0.0;
    for (std::size_t i = 0; i < diff.size(); ++i) {
        std::printf("  landmark #%zu: %.3f mm from PLUS's registration\n", i + 1, diff[i]);
        worst = std::max(worst, diff[i]);
    }
    std::printf("  FRE rms %.3f mm (PLUS's baseline: 0.198 mm); worst landmark difference %.3f mm\n",
                fit.result.fre_rms_mm, worst);
    // 0.5 mm: the issue's target. The two detectors average different frames of each wobbling
    // touch (the computed tip drifts ~1-2 mm within a touch as the handle pivots, through the
    // stylus calibration's 0.46 mm error), so the touch means differ by tenths of a mm; PLUS's own
    // test allows its result 0.1 mm / 0.2 deg against its baseline with its own detector.
    for (std::size_t i = 0; i < diff.size(); ++i) EXPECT_LE(diff[i], 0.5) << "landmark #" << i + 1;
    EXPECT_LT(fit.result.fre_rms_mm, 0.5);
}

TEST(PlusLandmarks, TheLiveDetectorFindsTheSameLandmarks) {
    // Sample by sample, as the clinical app feeds it, with the tolerance following the jitter seen so far.
    const PlusCase c = loadCase();
    TouchDetector live;
    std::size_t updates = 0;
    for (std::size_t i = 0; i < c.recording.samples.size(); ++i) {
        if (live.addTip(c.recording.timestamps_s[i], c.recording.samples[i].pose * c.tip, c.recording.samples[i].source))
            ++updates;
    }
    if (live.finish()) ++updates;
    std::printf("live: %zu touches taken, %zu after merging; tolerance at the end %.3f mm\n", updates,
                live.touches().size(), live.toleranceMm());
    const Fit fit = registerTouches(c.landmarks, live.touches());
    EXPECT_EQ(fit.result.used.size(), 8U);
    const auto diff = landmarkDifferences(c, fit.phantom_to_reference);
    for (std::size_t i = 0; i < diff.size(); ++i) EXPECT_LE(diff[i], 0.5) << "landmark #" << i + 1;
}

// The issue's case as a user runs it: `trident register` with the recording as the tracker points,
// the eight landmarks as the image points, nothing else. The rests are found and left out, and the
// registration is PLUS's within 0.5 mm at every landmark (see above for why 0.5 mm).
TEST(PlusLandmarks, TrackerRegisterTakesTheRecordingAsItIs) {
    const PlusCase c = loadCase();
    trident::test::TempDir dir;
    std::ostringstream csv;
    csv.precision(12);
    csv << "x,y,z\n";
    for (const auto& l : c.landmarks) csv << l.x() << "," << l.y() << "," << l.z() << "\n";
    const auto landmarks = dir.write("landmarks.csv", csv.str());
    std::ostringstream tip;
    tip.precision(12);
    tip << c.tip.x() << "," << c.tip.y() << "," << c.tip.z();
    const auto r = trident::test::runStdout(
        "register --image-points " + landmarks.string() + " --tracker-points " +
        (kData / "EightLandmarkPointsTrackedForPhantomRegistration.igs.mha").string() +
        " --tool Stylus --reference Reference --tip " + tip.str() + " --fle 0.5 --json");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j["accepted"].get<bool>());
    EXPECT_EQ(j["fiducials_used"], 8);
    EXPECT_EQ(j["extra_tracker_points"], nlohmann::json::array({0, 9}));
    EXPECT_EQ(j["touches"].size(), 10U);
    Eigen::Matrix4d m;
    for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = j["transform"]["matrix"][k].get<double>();
    Eigen::Isometry3d reference_to_phantom;
    reference_to_phantom.matrix() = m;
    const auto diff = landmarkDifferences(c, reference_to_phantom.inverse());
    for (std::size_t i = 0; i < diff.size(); ++i) EXPECT_LE(diff[i], 0.5) << "landmark #" << i + 1;
}
