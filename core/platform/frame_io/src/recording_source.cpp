#include "trident/frame_io/recording_source.hpp"

#include "trident/frame_io/frame_folder.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::frame_io {

RecordingFrameSource::RecordingFrameSource(std::shared_ptr<FrameSource> source, std::filesystem::path folder,
                                           std::size_t queue_sets)
    : source_(std::move(source)), folder_(std::move(folder)), queue_sets_(std::max<std::size_t>(1, queue_sets)) {
    std::error_code ec;
    std::filesystem::create_directories(folder_, ec);
    if (ec || !std::filesystem::is_directory(folder_))
        throw ConfigError(folder_.string(), "cannot create the recording folder: " + ec.message());
    if (!listFrameIndices(folder_).empty())
        throw ConfigError(folder_.string(), "already holds frame triplets; record into an empty folder");
}

RecordingFrameSource::~RecordingFrameSource() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
    }
    wake_.notify_all();
    if (writer_.joinable()) writer_.join();
}

void RecordingFrameSource::start() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = false;
    }
    if (!writer_.joinable()) writer_ = std::thread([this] { writerLoop(); });
    source_->start();
}

void RecordingFrameSource::stop() {
    source_->stop();
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
    }
    wake_.notify_all();
    if (writer_.joinable()) writer_.join();
}

std::optional<FrameSet> RecordingFrameSource::grab(std::chrono::milliseconds timeout) {
    auto set = source_->grab(timeout);
    if (!set) return set;
    {
        std::lock_guard lock(mutex_);
        ++stats_.delivered;
        if (!stats_.error.empty()) return set;
        if (queue_.size() >= queue_sets_) {
            ++stats_.dropped;
        } else {
            queue_.push_back(*set);
        }
    }
    wake_.notify_one();
    return set;
}

RecordingStats RecordingFrameSource::stats() const {
    std::lock_guard lock(mutex_);
    return stats_;
}

void RecordingFrameSource::writerLoop() {
    for (;;) {
        FrameSet set;
        {
            std::unique_lock lock(mutex_);
            wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
            if (queue_.empty()) return;  // stopping, and everything queued is written
            set = std::move(queue_.front());
            queue_.pop_front();
        }
        try {
            writeTriplet(folder_, set);
            std::lock_guard lock(mutex_);
            ++stats_.written;
        } catch (const std::exception& e) {
            std::lock_guard lock(mutex_);
            stats_.error = e.what();
            queue_.clear();
        }
    }
}

}  // namespace trident::frame_io
