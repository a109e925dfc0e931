// OpenCV YAML export and import of a calibrated rig (cv::FileStorage).
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <opencv2/core/eigen.hpp>

#include "trident/camera_calibration/calibration.hpp"

namespace trident::camera_calibration {
namespace {

cv::Mat toMat(const Eigen::MatrixXd& m) {
    cv::Mat out;
    cv::eigen2cv(m, out);
    return out;
}

Eigen::MatrixXd readMat(const cv::FileStorage& fs, const std::string& key, int rows, int cols,
                        const std::string& file) {
    const cv::FileNode node = fs[key];
    if (node.empty()) throw ConfigError(file + ": " + key, "missing");
    cv::Mat m;
    try {
        node >> m;
    } catch (const cv::Exception&) {
        throw ConfigError(file + ": " + key, "not an OpenCV matrix");
    }
    if (m.empty()) throw ConfigError(file + ": " + key, "not an OpenCV matrix");
    if (m.total() != static_cast<std::size_t>(rows * cols) || m.channels() != 1)
        throw ConfigError(file + ": " + key, "expected " + std::to_string(rows) + " x " + std::to_string(cols) +
                                                 " values, got " + std::to_string(m.rows) + " x " +
                                                 std::to_string(m.cols));
    m.convertTo(m, CV_64F);
    m = m.reshape(1, rows);
    Eigen::MatrixXd out;
    cv::cv2eigen(m, out);
    if (!out.allFinite()) throw ConfigError(file + ": " + key, "holds a non-finite value");
    return out;
}

}  // namespace

void saveOpenCvYaml(const camera::CameraRig& rig, const std::filesystem::path& path) {
    cv::FileStorage fs;
    try {
        fs.open(path.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    } catch (const cv::Exception& e) {
        throw ConfigError(path.string(), std::string("cannot write: ") + e.what());
    }
    if (!fs.isOpened()) throw ConfigError(path.string(), "cannot write");
    std::string world;
    for (const auto& c : rig.cameras)
        if (c.R().isIdentity(1e-12) && c.t().isZero(1e-12) && world.empty()) world = c.name();
    fs << "world" << world;
    fs << "cameras" << "[";
    for (const auto& c : rig.cameras) fs << c.name();
    fs << "]";
    for (const auto& c : rig.cameras) {
        const auto& in = c.intrinsics();
        fs << c.name() + "_image_size" << "[" << in.width << in.height << "]";
        fs << c.name() + "_camera_matrix" << toMat(in.K);
        Eigen::Matrix<double, 1, 5> d;
        for (int k = 0; k < 5; ++k) d(k) = in.dist[k];
        fs << c.name() + "_distortion_coefficients" << toMat(d);
        fs << c.name() + "_R" << toMat(c.R());
        fs << c.name() + "_t" << toMat(c.t());
    }
    fs.release();
}

camera::CameraRig loadOpenCvYaml(const std::filesystem::path& path) {
    const std::string file = path.string();
    if (!std::filesystem::is_regular_file(path)) throw ConfigError(file, "no such file");
    cv::FileStorage fs;
    try {
        fs.open(file, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
    } catch (const cv::Exception& e) {
        throw ConfigError(file, std::string("not an OpenCV YAML file: ") + e.err);
    }
    if (!fs.isOpened()) throw ConfigError(file, "cannot read as OpenCV YAML");
    const cv::FileNode names = fs["cameras"];
    if (names.empty() || !names.isSeq()) throw ConfigError(file + ": cameras", "missing, or not a sequence of names");
    camera::CameraRig rig;
    for (const auto& n : names) {
        if (!n.isString()) throw ConfigError(file + ": cameras", "expected camera names (strings)");
        const std::string name = n.string();
        if (rig.find(name)) throw ConfigError(file + ": cameras", "camera \"" + name + "\" listed twice");
        const cv::FileNode size = fs[name + "_image_size"];
        if (size.empty() || !size.isSeq() || size.size() != 2 || !size[0].isInt() || !size[1].isInt())
            throw ConfigError(file + ": " + name + "_image_size", "missing, or not [width, height]");
        camera::Intrinsics in;
        in.width = static_cast<int>(size[0]);
        in.height = static_cast<int>(size[1]);
        if (in.width <= 0 || in.height <= 0) throw ConfigError(file + ": " + name + "_image_size", "must be positive");
        in.K = readMat(fs, name + "_camera_matrix", 3, 3, file);
        if (!(in.K(0, 0) > 0) || !(in.K(1, 1) > 0) || in.K(1, 0) != 0 || in.K(2, 0) != 0 || in.K(2, 1) != 0 ||
            in.K(2, 2) != 1)
            throw ConfigError(file + ": " + name + "_camera_matrix",
                              "expected [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0");
        const auto d = readMat(fs, name + "_distortion_coefficients", 1, 5, file);
        for (int k = 0; k < 5; ++k) in.dist[k] = d(0, k);
        const Eigen::Matrix3d R = readMat(fs, name + "_R", 3, 3, file);
        if (!(R.transpose() * R).isIdentity(1e-6) || R.determinant() < 0)
            throw ConfigError(file + ": " + name + "_R", "not a rotation matrix");
        const Eigen::Vector3d t = readMat(fs, name + "_t", 3, 1, file);
        rig.cameras.emplace_back(name, in, R, t);
    }
    if (rig.cameras.empty()) throw ConfigError(file + ": cameras", "no camera listed");
    return rig;
}

}  // namespace trident::camera_calibration
