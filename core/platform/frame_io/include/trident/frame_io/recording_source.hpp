#pragma once
// A frame source that records what another one delivers: each FrameSet passes through unchanged and a
// copy is written to a folder in the BRIEF section 4 layout (NNNNNN_<camera>.png) by a writer thread.
// The tracking thread never waits for the disk: when the bounded queue is full the set is dropped from
// the recording (not from tracking) and counted.
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "trident/sdk/image.hpp"

namespace trident::frame_io {

struct RecordingStats {
    std::uint64_t delivered = 0;  // sets passed through
    std::uint64_t written = 0;    // sets on disk
    std::uint64_t dropped = 0;    // sets not recorded because the queue was full
    std::string error;            // the first write error; recording stops there, tracking goes on
};

class RecordingFrameSource final : public FrameSource {
public:
    // `folder` must exist (or be creatable) and hold no frame triplets yet; throws ConfigError otherwise.
    RecordingFrameSource(std::shared_ptr<FrameSource> source, std::filesystem::path folder, std::size_t queue_sets = 64);
    ~RecordingFrameSource() override;
    RecordingFrameSource(const RecordingFrameSource&) = delete;
    RecordingFrameSource& operator=(const RecordingFrameSource&) = delete;

    void configure(const PluginConfig& config) override { source_->configure(config); }
    std::vector<std::string> cameraNames() const override { return source_->cameraNames(); }
    void start() override;
    // Stops the source, then writes what is queued before returning.
    void stop() override;
    std::optional<FrameSet> grab(std::chrono::milliseconds timeout) override;
    std::vector<CameraStatistics> statistics() const override { return source_->statistics(); }

    RecordingStats stats() const;
    const std::filesystem::path& folder() const { return folder_; }

private:
    void writerLoop();

    std::shared_ptr<FrameSource> source_;
    std::filesystem::path folder_;
    std::size_t queue_sets_;
    mutable std::mutex mutex_;
    std::condition_variable wake_;
    std::deque<FrameSet> queue_;
    RecordingStats stats_;
    bool stopping_ = false;
    std::thread writer_;
};

}  // namespace trident::frame_io
