#include "trident/camera/calibration_file.hpp"

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>

namespace trident::camera {
namespace {

using config::describe;
using config::Json;
using config::JsonReader;

constexpr double kOrthonormalTolerance = 1e-6;  // max |R^T R - I|
constexpr double kWorldTolerance = 1e-9;        // the middle camera's |R - I| and |t| (mm)

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

// Error on element `index` of array `key` of `node`.
[[noreturn]] void failElement(const JsonReader& node, std::string_view key, std::size_t index,
                              const std::string& message) {
    throw ConfigError(node.where(key) + "/" + std::to_string(index), message);
}

Eigen::Matrix3d matrix3(const std::vector<double>& v) {
    Eigen::Matrix3d M;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) M(i, j) = v[static_cast<std::size_t>(3 * i + j)];
    return M;
}

CameraModel readCamera(const JsonReader& cam) {
    cam.expectObject({"name", "image_size", "K", "dist", "R", "t"});
    const std::string name = cam.requiredString("name");
    if (name != kLeft && name != kMiddle && name != kRight) {
        cam.fail("name", "unknown camera name \"" + name + "\"; expected left, middle or right");
    }

    Intrinsics in;
    const auto size = cam.requiredNumbers("image_size", 2);
    for (std::size_t i = 0; i < 2; ++i) {
        if (size[i] < 1.0 || size[i] > 1e6 || size[i] != std::floor(size[i])) {
            failElement(cam, "image_size", i,
                        "expected a positive whole number of pixels, got " + describe(cam.node()["image_size"][i]));
        }
    }
    in.width = static_cast<int>(size[0]);
    in.height = static_cast<int>(size[1]);

    in.K = matrix3(cam.requiredNumbers("K", 9));
    if (!(in.K(0, 0) > 0.0)) failElement(cam, "K", 0, "focal length fx must be positive, got " + num(in.K(0, 0)));
    if (!(in.K(1, 1) > 0.0)) failElement(cam, "K", 4, "focal length fy must be positive, got " + num(in.K(1, 1)));
    const std::pair<int, int> zeros[] = {{1, 0}, {2, 0}, {2, 1}};
    for (const auto& [i, j] : zeros) {
        if (in.K(i, j) != 0.0) {
            failElement(cam, "K", static_cast<std::size_t>(3 * i + j),
                        "K must be [fx s cx; 0 fy cy; 0 0 1], this element must be 0, got " + num(in.K(i, j)));
        }
    }
    if (std::abs(in.K(2, 2) - 1.0) > 1e-12) failElement(cam, "K", 8, "K[2][2] must be 1, got " + num(in.K(2, 2)));

    const auto dist = cam.requiredNumbers("dist", 5);
    std::copy(dist.begin(), dist.end(), in.dist.begin());

    const Eigen::Matrix3d R = matrix3(cam.requiredNumbers("R", 9));
    const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    const double det = R.determinant();
    if (ortho > kOrthonormalTolerance) {
        cam.fail("R", "not a rotation: R is not orthonormal, max |R^T R - I| = " + num(ortho) +
                          " (tolerance " + num(kOrthonormalTolerance) + "), det(R) = " + num(det));
    }
    if (det < 0.0) {
        cam.fail("R", "not a rotation: det(R) = " + num(det) + " (a reflection), max |R^T R - I| = " + num(ortho));
    }
    const Eigen::Vector3d t = cam.requiredVector3("t");
    return {name, in, R, t};
}

}  // namespace

CameraRig readCalibration(const JsonReader& root) {
    root.expectObject({"world", "cameras"});
    const std::string world = root.requiredString("world");
    if (world != kMiddle) {
        root.fail("world", "expected \"middle\" (the world frame is the middle camera's, paper eqs. 1-6), got \"" +
                               world + "\"");
    }
    CameraRig rig;
    std::set<std::string> names;
    const auto cams = root.array("cameras");
    for (const auto& cam : cams) {
        rig.cameras.push_back(readCamera(cam));
        if (!names.insert(rig.cameras.back().name()).second) {
            cam.fail("name", "duplicate camera name \"" + rig.cameras.back().name() + "\"");
        }
    }
    const auto middle = rig.indexOf(kMiddle);
    if (!middle) root.fail("cameras", "no \"middle\" camera; it defines the world frame (world = \"middle\")");
    if (rig.cameras.size() < 2) {
        root.fail("cameras", "expected at least 2 cameras, got " + std::to_string(rig.cameras.size()));
    }
    const CameraModel& m = rig.cameras[*middle];
    const JsonReader& mj = cams[*middle];
    const double dR = (m.R() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (dR > kWorldTolerance) {
        mj.fail("R", "the middle camera defines the world frame and must have R = I, got max |R - I| = " + num(dR));
    }
    if (m.t().norm() > kWorldTolerance) {
        mj.fail("t", "the middle camera defines the world frame and must have t = 0, got |t| = " + num(m.t().norm()) +
                         " mm");
    }
    return rig;
}

CameraRig parseCalibration(std::string_view text, const std::string& source) {
    const Json j = config::parseJson(text, source);
    return readCalibration(JsonReader(j, source));
}

CameraRig loadCalibration(const std::filesystem::path& path) {
    const Json j = config::readJsonFile(path);
    return readCalibration(JsonReader(j, path.string()));
}

Json toJson(const CameraRig& rig) {
    Json cams = Json::array();
    for (const auto& c : rig.cameras) {
        Json K = Json::array(), R = Json::array();
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                K.push_back(c.K()(i, j));
                R.push_back(c.R()(i, j));
            }
        }
        const auto& d = c.intrinsics().dist;
        cams.push_back({{"name", c.name()},
                        {"image_size", {c.intrinsics().width, c.intrinsics().height}},
                        {"K", K},
                        {"dist", {d[0], d[1], d[2], d[3], d[4]}},
                        {"R", R},
                        {"t", {c.t().x(), c.t().y(), c.t().z()}}});
    }
    return {{"world", std::string(kMiddle)}, {"cameras", cams}};
}

void saveCalibration(const CameraRig& rig, const std::filesystem::path& path) {
    const Json j = toJson(rig);
    readCalibration(JsonReader(j, path.string()));  // never write a file that would not load
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << j.dump(2) << '\n';
    out.close();
    if (!out) throw ConfigError(path.string(), "cannot be written");
}

}  // namespace trident::camera
