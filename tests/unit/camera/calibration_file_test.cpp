#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <functional>

#include "../test_files.hpp"
#include "trident/camera/calibration_file.hpp"
#include "trident/camera/simulated_rig.hpp"

using namespace trident::camera;
using trident::ConfigError;
using trident::config::Json;

namespace {

Json validJson() { return toJson(makeSimulatedRig({.triangular = true})); }

// Writes `j` (with the string "@RAW@" replaced by `raw`, for values JSON cannot hold) to cal.json,
// loads it and returns the error message, or "<no error>".
std::string loadError(const Json& j, const std::string& raw = "") {
    const trident::test::TempDir dir;
    std::string text = j.dump(2);
    if (const auto at = text.find("\"@RAW@\""); at != std::string::npos) text.replace(at, 7, raw);
    const auto path = dir.write("cal.json", text);
    try {
        loadCalibration(path);
    } catch (const ConfigError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(path.string()), std::string::npos) << "no file name in: " << msg;
        return msg;
    }
    return "<no error>";
}

bool has(const std::string& msg, const std::string& part) { return msg.find(part) != std::string::npos; }

#define EXPECT_ERROR(json, path, text)                                                \
    do {                                                                              \
        const std::string m_ = loadError(json);                                       \
        EXPECT_TRUE(has(m_, std::string(": ") + (path) + ": ")) << "path " << (path) << " in: " << m_; \
        EXPECT_TRUE(has(m_, text)) << m_;                                             \
    } while (0)

}  // namespace

TEST(CalibrationFile, SaveLoadRoundTripIsExact) {
    const trident::test::TempDir dir;
    CameraRig rig = makeSimulatedRig({.triangular = true});
    // Awkward values: skew, tangential terms, a rotation from an axis-angle.
    Intrinsics in = rig.cameras[0].intrinsics();
    in.K(0, 1) = 0.123456789012345;
    in.dist = {-0.0512345678901, 0.0201, 1.1e-4, -3.3e-5, 1e-7};
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.31234, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    rig.cameras[0] = CameraModel("left", in, R, {-250.123456789, 150.0 / 7.0, 1e-3 / 3.0});
    const auto path = dir.path() / "rig.json";
    saveCalibration(rig, path);
    const CameraRig back = loadCalibration(path);
    ASSERT_EQ(back.cameras.size(), rig.cameras.size());
    for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
        const CameraModel &a = rig.cameras[i], &b = back.cameras[i];
        EXPECT_EQ(a.name(), b.name());
        EXPECT_EQ(a.K(), b.K());
        EXPECT_EQ(a.intrinsics().dist, b.intrinsics().dist);
        EXPECT_EQ(a.intrinsics().width, b.intrinsics().width);
        EXPECT_EQ(a.intrinsics().height, b.intrinsics().height);
        EXPECT_EQ(a.R(), b.R());
        EXPECT_EQ(a.t(), b.t());
    }
    EXPECT_EQ(toJson(back), toJson(rig));
}

TEST(CalibrationFile, ParsesTheBriefFormat) {
    const CameraRig rig = parseCalibration(R"({"world": "middle", "cameras": [
      {"name": "middle", "image_size": [2048, 1088], "K": [2909, 0, 1023.5, 0, 2909, 543.5, 0, 0, 1],
       "dist": [-0.05, 0.02, 0, 0, 0], "R": [1, 0, 0, 0, 1, 0, 0, 0, 1], "t": [0, 0, 0]},
      {"name": "right", "image_size": [2048, 1088], "K": [2909, 0, 1023.5, 0, 2909, 543.5, 0, 0, 1],
       "dist": [-0.05, 0.02, 0, 0, 0], "R": [1, 0, 0, 0, 1, 0, 0, 0, 1], "t": [-250, 0, 0]}]})",
                                           "inline.json");
    ASSERT_EQ(rig.cameras.size(), 2u);
    EXPECT_EQ(rig.at("right").center(), Eigen::Vector3d(250, 0, 0));
    EXPECT_EQ(rig.at("middle").intrinsics().width, 2048);
    const std::string msg = [] {
        try {
            parseCalibration("{\"world\": \"middle\",\n \"cameras\": [}", "inline.json");
        } catch (const ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("<no error>");
    }();
    EXPECT_TRUE(has(msg, "inline.json:2:")) << msg;
}

TEST(CalibrationFile, UnknownKeys) {
    Json j = validJson();
    j["calibrated_by"] = "me";
    EXPECT_ERROR(j, "/calibrated_by", "unknown key");
    j = validJson();
    j["cameras"][2]["focal"] = 16;
    EXPECT_ERROR(j, "/cameras/2/focal", "unknown key");
}

TEST(CalibrationFile, WrongSizesAndTypes) {
    Json j = validJson();
    j["cameras"][0]["K"].erase(8);
    EXPECT_ERROR(j, "/cameras/0/K", "expected an array of 9 finite numbers, got an array of 8");
    j = validJson();
    j["cameras"][1]["dist"] = {-0.05, 0.02};
    EXPECT_ERROR(j, "/cameras/1/dist", "array of 5");
    j = validJson();
    j["cameras"][0]["t"] = "0 0 0";
    EXPECT_ERROR(j, "/cameras/0/t", "array of 3");
    j = validJson();
    j["cameras"][0].erase("R");
    EXPECT_ERROR(j, "/cameras/0/R", "required field is missing");
    j = validJson();
    j["cameras"] = Json::object();
    EXPECT_ERROR(j, "/cameras", "expected an array");
}

TEST(CalibrationFile, NonFiniteValuesNameTheElement) {
    Json j = validJson();
    j["cameras"][0]["K"][4] = "NaN";
    EXPECT_ERROR(j, "/cameras/0/K/4", "finite number, got a string (\"NaN\")");
    j = validJson();
    j["cameras"][2]["t"][1] = nullptr;
    EXPECT_ERROR(j, "/cameras/2/t/1", "finite number, got null");
    j = validJson();
    j["cameras"][0]["dist"][0] = "inf";
    EXPECT_ERROR(j, "/cameras/0/dist/0", "finite number");
    j = validJson();
    j["cameras"][0]["R"][3] = "@RAW@";  // a literal that overflows a double: refused while parsing
    const std::string m = loadError(j, "1e999");
    EXPECT_TRUE(has(m, "invalid JSON (number overflow parsing '1e999'")) << m;
    j = validJson();
    j["cameras"][0]["image_size"][0] = true;
    EXPECT_ERROR(j, "/cameras/0/image_size/0", "finite number");
}

TEST(CalibrationFile, RotationMustBeARotation) {
    Json j = validJson();
    j["cameras"][0]["R"][0] = j["cameras"][0]["R"][0].get<double>() * 1.05;
    EXPECT_ERROR(j, "/cameras/0/R", "not orthonormal, max |R^T R - I| = ");
    EXPECT_TRUE(has(loadError(j), "det(R) = "));
    j = validJson();
    for (int k = 0; k < 3; ++k) j["cameras"][2]["R"][k] = -j["cameras"][2]["R"][k].get<double>();  // flip row 0
    EXPECT_ERROR(j, "/cameras/2/R", "det(R) = -1 (a reflection)");
}

TEST(CalibrationFile, IntrinsicMatrixChecks) {
    Json j = validJson();
    j["cameras"][0]["K"][0] = 0.0;
    EXPECT_ERROR(j, "/cameras/0/K/0", "fx must be positive");
    j = validJson();
    j["cameras"][0]["K"][4] = -2909.0;
    EXPECT_ERROR(j, "/cameras/0/K/4", "fy must be positive");
    j = validJson();
    j["cameras"][0]["K"][8] = 2.0;
    EXPECT_ERROR(j, "/cameras/0/K/8", "K[2][2] must be 1");
    j = validJson();
    j["cameras"][0]["K"][6] = 0.1;
    EXPECT_ERROR(j, "/cameras/0/K/6", "must be 0");
}

TEST(CalibrationFile, CameraNames) {
    Json j = validJson();
    j["cameras"][0]["name"] = "centre";
    EXPECT_ERROR(j, "/cameras/0/name", "unknown camera name \"centre\"");
    j = validJson();
    j["cameras"][2]["name"] = "left";
    EXPECT_ERROR(j, "/cameras/2/name", "duplicate camera name \"left\"");
    j = validJson();
    j["cameras"].erase(1);
    EXPECT_ERROR(j, "/cameras", "no \"middle\" camera");
    j = validJson();
    j["cameras"].erase(2);
    j["cameras"].erase(0);
    EXPECT_ERROR(j, "/cameras", "at least 2 cameras");
}

TEST(CalibrationFile, WorldIsTheMiddleCamera) {
    Json j = validJson();
    j["world"] = "left";
    EXPECT_ERROR(j, "/world", "expected \"middle\"");
    j = validJson();
    j["cameras"][1]["R"] = j["cameras"][0]["R"];
    EXPECT_ERROR(j, "/cameras/1/R", "must have R = I");
    j = validJson();
    j["cameras"][1]["t"][0] = 0.5;
    EXPECT_ERROR(j, "/cameras/1/t", "must have t = 0");
}

TEST(CalibrationFile, ImageSizeMustBePositive) {
    Json j = validJson();
    j["cameras"][0]["image_size"][1] = 0;
    EXPECT_ERROR(j, "/cameras/0/image_size/1", "positive whole number");
    j = validJson();
    j["cameras"][0]["image_size"][0] = -2048;
    EXPECT_ERROR(j, "/cameras/0/image_size/0", "positive whole number");
    j = validJson();
    j["cameras"][0]["image_size"][0] = 2048.5;
    EXPECT_ERROR(j, "/cameras/0/image_size/0", "positive whole number");
}

TEST(CalibrationFile, SaveRefusesAnInvalidRigAndMissingFilesAreNamed) {
    const trident::test::TempDir dir;
    CameraRig rig = makeSimulatedRig();
    rig.cameras[1] = CameraModel("middle", rig.cameras[1].intrinsics(), Eigen::Matrix3d::Identity(), {1, 0, 0});
    const auto path = dir.path() / "bad.json";
    EXPECT_THROW(saveCalibration(rig, path), ConfigError);
    EXPECT_FALSE(std::filesystem::exists(path));
    try {
        loadCalibration(dir.path() / "absent.json");
        FAIL() << "no error";
    } catch (const ConfigError& e) {
        EXPECT_TRUE(has(e.what(), "absent.json: file not found")) << e.what();
    }
}
