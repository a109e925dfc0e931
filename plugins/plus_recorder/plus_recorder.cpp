// plus_recorder: records the tracking stream to a PLUS sequence file (core/platform/igt), on its own writer
// thread so the tracking thread never waits for the disk. A tracking sink.
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "trident/config/json_reader.hpp"
#include "trident/igt/sequence_file.hpp"
#include "trident/igt/tracking_sequence.hpp"
#include "trident/sdk/sdk.hpp"

namespace {

class PlusRecorder final : public trident::TrackingSink {
public:
    ~PlusRecorder() override { stop(); }

    void configure(const trident::PluginConfig& config, const std::vector<trident::ToolDefinition>& tools) override {
        const auto json = trident::config::parseJson(config.params_json, config.where());
        const trident::config::JsonReader root(json, config.source, config.pointer);
        root.expectObject({"file", "overwrite", "reference", "tracker_name", "queue_frames"});
        const std::filesystem::path file = root.requiredString("file");
        file_ = file.is_absolute() ? file : config.base_dir / file;
        const auto ext = file_.extension().string();
        if (ext != ".mha" && ext != ".mhd") root.fail("file", "expected a .mha or .mhd file name, got '" + file_.string() + "'");
        if (!std::filesystem::is_directory(file_.parent_path())) {
            root.fail("file", "folder " + file_.parent_path().string() + " does not exist");
        }
        const bool overwrite = root.optionalBool("overwrite", false);
        if (!overwrite && std::filesystem::exists(file_)) {
            root.fail("file", file_.string() + " exists; set \"overwrite\": true to replace it");
        }
        options_.reference_tool = root.optionalString("reference").value_or("");
        options_.tracker_name = root.optionalString("tracker_name").value_or(trident::igt::kTrackerName);
        if (options_.tracker_name.empty()) root.fail("tracker_name", "expected a non-empty name");
        if (!options_.reference_tool.empty()) {
            bool found = false;
            for (const auto& t : tools) found = found || t.name == options_.reference_tool;
            if (!found) root.fail("reference", "'" + options_.reference_tool + "' is not a tool of the site");
        }
        queue_frames_ = static_cast<std::size_t>(root.optionalInteger("queue_frames", 10000, 1, 10000000));
        source_ = config.source;
    }

    void start() override {
        if (file_.empty()) throw std::runtime_error("plus_recorder: start() before configure()");
        if (writer_thread_.joinable()) return;
        trident::igt::SequenceWriterOptions wo;
        wo.header = {{"TridentSource", source_.empty() ? std::string("trident") : source_}};
        writer_.emplace(file_, wo);  // throws ConfigError naming the file when it cannot be created
        quit_ = false;
        writer_thread_ = std::thread([this] { run(); });
    }

    void stop() override {
        if (!writer_thread_.joinable()) return;
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            quit_ = true;
        }
        cv_.notify_one();
        writer_thread_.join();
        try {
            writer_->close();
        } catch (const std::exception& e) {
            const std::lock_guard<std::mutex> lock(mutex_);
            error_ = e.what();
        }
    }

    void consume(const trident::TrackingFrame& frame) override {
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            if (!writer_thread_.joinable() || quit_) return;
            // A failed recording (a full disk) is the shell's alarm: it drops this sink, tracking goes on.
            if (!error_.empty()) throw std::runtime_error(error_);
            if (queue_.size() >= queue_frames_) {
                ++dropped_;
                return;
            }
            queue_.push_back(frame);
        }
        cv_.notify_one();
    }

    std::string statusLine() const override {
        const std::lock_guard<std::mutex> lock(mutex_);
        std::string s = "recording " + file_.filename().string() + ": " + std::to_string(written_) + " frames";
        if (dropped_ > 0) s += ", " + std::to_string(dropped_) + " dropped";
        if (!error_.empty()) s += ", error: " + error_;
        return s;
    }

private:
    void run() {
        std::optional<trident::SteadyClock::time_point> t0;
        std::deque<trident::TrackingFrame> batch;
        for (;;) {
            {
                std::unique_lock<std::mutex> lock(mutex_);
                cv_.wait(lock, [this] { return quit_ || !queue_.empty(); });
                if (queue_.empty() && quit_) return;
                batch.swap(queue_);
            }
            std::size_t n = 0;
            try {
                for (const auto& f : batch) {
                    if (!t0) t0 = f.timestamp.time;
                    const double t = std::chrono::duration<double>(f.timestamp.time - *t0).count();
                    writer_->append(trident::igt::toSequenceFrame(f, t, options_));
                    ++n;
                }
            } catch (const std::exception& e) {
                const std::lock_guard<std::mutex> lock(mutex_);
                error_ = e.what();
            }
            batch.clear();
            const std::lock_guard<std::mutex> lock(mutex_);
            written_ += n;
        }
    }

    std::filesystem::path file_;
    std::string source_;
    trident::igt::RecordOptions options_;
    std::size_t queue_frames_ = 10000;
    std::optional<trident::igt::SequenceWriter> writer_;
    std::thread writer_thread_;
    mutable std::mutex mutex_;
    std::condition_variable cv_;
    std::deque<trident::TrackingFrame> queue_;
    bool quit_ = false;
    std::uint64_t written_ = 0, dropped_ = 0;
    std::string error_;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"plus_recorder", "0.1.0", "Records tool poses to a PLUS sequence file (.mha) for PLUS and 3D Slicer"};
    d.factories.tracking_sink = trident::makeFactory<trident::TrackingSink, PlusRecorder>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
