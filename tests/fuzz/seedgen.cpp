// Seeds written by Trident's own writers: OpenIGTLink messages (the igt encoders, header versions 1 and 2).
// Usage: trident_fuzz_seedgen SEED_DIR
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "trident/igt/igtl_codec.hpp"

namespace {

void write(const std::filesystem::path& file, const std::string& bytes) {
    std::filesystem::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << bytes;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: trident_fuzz_seedgen SEED_DIR\n";
        return 2;
    }
    namespace igt = trident::igt;
    const std::filesystem::path out(argv[1]);
    const auto time = igt::SystemTime(std::chrono::seconds(1700000000));
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0, 0.6, 0.8)).toRotationMatrix();
    pose.translation() = Eigen::Vector3d(12.5, -3.0, 880.0);
    const igt::MetaData meta{{"TransformStatus", "OK"}, {"ToolStatus", "DEGRADED"}};
    std::vector<igt::TrackingElement> tools{{"handpiece", 2, pose}, {"reference", 2, Eigen::Isometry3d::Identity()}};
    const igt::StatusContent status{igt::status_code::kNotFound, 3, "NOT_VISIBLE", "handpiece out of view"};
    const auto dir = out / "igtl_message";
    for (int v : {1, 2}) {
        const std::string s = std::to_string(v);
        write(dir / ("transform_v" + s), igt::encodeTransform("handpiece", pose, time, meta, v, 7));
        write(dir / ("tdata_v" + s), igt::encodeTrackingData("Tracker", tools, time, meta, v, 8));
        write(dir / ("status_v" + s), igt::encodeStatus("handpiece", status, time, meta, v, 9));
        write(dir / ("stream_v" + s), igt::encodeStatus("handpiece", status, time, {}, v) +
                                          igt::encodeTransform("handpiece", pose, time, {}, v) +
                                          igt::encodeTrackingData("Tracker", tools, time, meta, v));
    }
    return 0;
}
