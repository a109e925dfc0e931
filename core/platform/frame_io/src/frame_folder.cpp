#include "trident/frame_io/frame_folder.hpp"

#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "trident/config/text_fields.hpp"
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

namespace {
constexpr const char* kTimingHeader = "frame,camera,trigger_index,timestamp_us";

// A whole token as an integer of type T (no sign for unsigned T); nullopt when it is not, or out of range.
template <class T>
std::optional<T> integer(std::string_view token) {
    T value{};
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (error != std::errc{} || end != token.data() + token.size() || token.empty()) return std::nullopt;
    return value;
}
}  // namespace

std::optional<FrameTiming> loadTiming(const fs::path& dir) {
    const fs::path file = dir / kTimingFile;
    std::error_code ec;
    if (!fs::exists(file, ec)) return std::nullopt;
    std::ifstream in(file, std::ios::binary);
    if (!in) throw ConfigError(file.string(), "cannot be read");
    FrameTiming timing;
    std::string line;
    for (std::size_t n = 1; std::getline(in, line); ++n) {
        const std::string where = file.string() + ":" + std::to_string(n);
        const auto text = config::trim(line);
        if (text.empty() || (n == 1 && text == kTimingHeader)) continue;
        const auto fields = config::splitComma(text);
        if (fields.size() != 4) {
            throw ConfigError(where, "expected 4 fields \"" + std::string(kTimingHeader) + "\", got " +
                                         std::to_string(fields.size()));
        }
        const auto frame = integer<std::uint64_t>(fields[0]);
        const auto trigger = integer<std::uint64_t>(fields[2]);
        const auto time = integer<std::int64_t>(fields[3]);
        if (!frame) throw ConfigError(where, "frame: expected a whole number, got " + config::quoted(fields[0]));
        if (fields[1].empty()) throw ConfigError(where, "camera: expected a camera name");
        if (!trigger) throw ConfigError(where, "trigger_index: expected a whole number, got " + config::quoted(fields[2]));
        if (!time) throw ConfigError(where, "timestamp_us: expected an integer, got " + config::quoted(fields[3]));
        // readTriplet converts it to the steady clock's nanoseconds: keep that in range (about +-292 years).
        constexpr std::int64_t kMaxUs = std::numeric_limits<std::int64_t>::max() / 1000;
        if (*time > kMaxUs || *time < -kMaxUs) {
            throw ConfigError(where, "timestamp_us: out of range, got " + config::quoted(fields[3]));
        }
        const auto [row, added] = timing.try_emplace({*frame, std::string(fields[1])}, CameraTiming{*trigger, *time, n});
        if (!added) {
            throw ConfigError(where, "frame " + std::to_string(*frame) + ", camera " + std::string(fields[1]) +
                                         " is already on line " + std::to_string(row->second.line) +
                                         " (two recordings in one folder?)");
        }
    }
    return timing;
}

FrameSet readTriplet(const fs::path& dir, std::uint64_t index, const std::vector<std::string>& cameras,
                     const std::map<std::string, std::pair<int, int>>& expected_size, const std::optional<FrameTiming>& timing) {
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
                } else if (timing && !timing->count({index, cam})) {
                    f.status = CameraStatus::MISSING;
                    f.error = file.filename().string() + ": no row in " + kTimingFile + ", its synchronisation is unknown";
                } else {
                    if (timing) {
                        const CameraTiming& t = timing->at({index, cam});
                        f.trigger_index = t.trigger_index;
                        f.timestamp.time = SteadyClock::time_point(
                            std::chrono::duration_cast<SteadyClock::duration>(std::chrono::microseconds(t.timestamp_us)));
                    }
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
    const fs::path timing_file = dir / kTimingFile;
    std::error_code ec;
    const bool new_timing = !fs::exists(timing_file, ec);
    std::ofstream timing(timing_file, std::ios::app | std::ios::binary);
    if (!timing) throw Error(timing_file.string() + ": cannot be written");
    if (new_timing) timing << kTimingHeader << "\n";
    for (const auto& [cam, f] : frames.cameras) {
        if (!f.image) continue;
        writeImage(framePath(dir, frames.trigger_index, cam), *f.image);
        const auto us = std::chrono::duration_cast<std::chrono::microseconds>(f.timestamp.time.time_since_epoch());
        timing << frames.trigger_index << "," << cam << "," << f.trigger_index << "," << us.count() << "\n";
    }
    if (!timing.flush()) throw Error(timing_file.string() + ": cannot be written");
}

}  // namespace trident::frame_io
