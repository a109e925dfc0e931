#include "trident/frame_io/frame_folder.hpp"

#include <cstdio>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "trident/sdk/errors.hpp"

namespace trident::frame_io {
namespace fs = std::filesystem;

Image readImage(const fs::path& file) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw ConfigError(file.string(), "file not found");
    cv::Mat m;
    try {
        m = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
        throw ConfigError(file.string(), std::string("unreadable image (") + e.what() + ")");
    }
    if (m.empty()) throw ConfigError(file.string(), "unreadable image (not a PNG or other format OpenCV decodes)");
    if (m.channels() != 1) {
        throw ConfigError(file.string(), "expected a greyscale image, got " + std::to_string(m.channels()) + " channels");
    }
    Image img;
    img.width = m.cols;
    img.height = m.rows;
    if (m.depth() == CV_8U) {
        img.format = PixelFormat::Mono8;
    } else if (m.depth() == CV_16U) {
        img.format = PixelFormat::Mono16;
    } else {
        throw ConfigError(file.string(), "expected 8- or 16-bit pixels");
    }
    const std::size_t row = static_cast<std::size_t>(m.cols) * img.bytesPerPixel();
    img.bytes.resize(row * static_cast<std::size_t>(m.rows));
    for (int y = 0; y < m.rows; ++y) std::memcpy(img.bytes.data() + row * static_cast<std::size_t>(y), m.ptr(y), row);
    return img;
}

void writeImage(const fs::path& file, const Image& image) {
    if (image.empty()) throw Error(file.string() + ": no image to write");
    const int type = image.format == PixelFormat::Mono8 ? CV_8UC1 : CV_16UC1;
    const cv::Mat m(image.height, image.width, type, const_cast<std::uint8_t*>(image.bytes.data()));
    if (!cv::imwrite(file.string(), m)) throw Error(file.string() + ": cannot write the image");
}

fs::path framePath(const fs::path& dir, std::uint64_t index, const std::string& camera) {
    char name[64];
    std::snprintf(name, sizeof name, "%06llu_", static_cast<unsigned long long>(index));
    return dir / (std::string(name) + camera + ".png");
}

std::vector<std::uint64_t> listFrameIndices(const fs::path& dir) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw ConfigError(dir.string(), "not a folder of frame triplets");
    std::set<std::uint64_t> indices;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        const auto underscore = name.find('_');
        if (underscore == 0 || underscore == std::string::npos || e.path().extension() != ".png") continue;
        const std::string digits = name.substr(0, underscore);
        if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
        indices.insert(std::stoull(digits));
    }
    return {indices.begin(), indices.end()};
}

FrameSet readTriplet(const fs::path& dir, std::uint64_t index, const std::vector<std::string>& cameras,
                     const std::map<std::string, std::pair<int, int>>& expected_size) {
    FrameSet set;
    set.trigger_index = index;
    for (const auto& cam : cameras) {
        CameraFrame f;
        f.trigger_index = index;
        f.timestamp.frame_index = index;
        const fs::path file = framePath(dir, index, cam);
        std::error_code ec;
        if (!fs::exists(file, ec)) {
            f.status = CameraStatus::MISSING;
            f.error = file.filename().string() + ": no frame";
        } else {
            try {
                Image img = readImage(file);
                const auto it = expected_size.find(cam);
                if (it != expected_size.end() && (img.width != it->second.first || img.height != it->second.second)) {
                    f.status = CameraStatus::MISSING;
                    f.error = file.string() + ": image is " + std::to_string(img.width) + "x" +
                              std::to_string(img.height) + ", the calibration expects " +
                              std::to_string(it->second.first) + "x" + std::to_string(it->second.second);
                } else {
                    f.status = CameraStatus::OK;
                    f.image = std::move(img);
                }
            } catch (const ConfigError& e) {
                f.status = CameraStatus::MISSING;
                f.error = e.what();
            }
        }
        set.cameras[cam] = std::move(f);
    }
    return set;
}

void writeTriplet(const fs::path& dir, const FrameSet& frames) {
    fs::create_directories(dir);
    for (const auto& [cam, f] : frames.cameras) {
        if (f.image) writeImage(framePath(dir, frames.trigger_index, cam), *f.image);
    }
}

}  // namespace trident::frame_io
