#include "trident/genicam/camera_rig.hpp"

#include <arv.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace trident::genicam {
namespace {

using Clock = SteadyClock;

using SystemClock = std::chrono::system_clock;

// The first instant k / rate_hz of the host's wall clock after `now`: every camera thread computes the
// same instants, so software triggers go out together.
SystemClock::time_point nextTriggerSlot(SystemClock::time_point now, double rate_hz) {
    const double t = std::chrono::duration<double>(now.time_since_epoch()).count();
    const double slot = (std::floor(t * rate_hz) + 1.0) / rate_hz;
    return SystemClock::time_point(std::chrono::duration_cast<SystemClock::duration>(std::chrono::duration<double>(slot)));
}

double msSince(Clock::time_point t, Clock::time_point now = Clock::now()) {
    return std::chrono::duration<double, std::milli>(now - t).count();
}

// Aravis keeps one process-wide device list; every use of it (discovery, arv_camera_new) is serialised.
std::mutex& discoveryMutex() {
    static std::mutex m;
    return m;
}

std::string takeError(GError*& e, const std::string& what) {
    std::string msg = what + ": " + (e && e->message ? e->message : "unknown error");
    if (e) g_clear_error(&e);
    return msg;
}

std::string str(const char* s) { return s ? s : ""; }

const char* bufferStatusName(ArvBufferStatus s) {
    switch (s) {
        case ARV_BUFFER_STATUS_SUCCESS: return "success";
        case ARV_BUFFER_STATUS_CLEARED: return "cleared";
        case ARV_BUFFER_STATUS_TIMEOUT: return "timeout before all packets arrived";
        case ARV_BUFFER_STATUS_MISSING_PACKETS: return "missing packets";
        case ARV_BUFFER_STATUS_WRONG_PACKET_ID: return "wrong packet id";
        case ARV_BUFFER_STATUS_SIZE_MISMATCH: return "image larger than the buffer";
        case ARV_BUFFER_STATUS_FILLING: return "still filling";
        case ARV_BUFFER_STATUS_ABORTED: return "aborted";
        default: return "unknown status";
    }
}

std::int64_t realtimeNs() { return g_get_real_time() * 1000; }

// One camera: open, configure, stream; used only from its own thread.
class AravisCamera {
public:
    AravisCamera(CameraSettings cam, const RigSettings& rig) : cam_(std::move(cam)), rig_(rig) {}
    ~AravisCamera() { close(false); }
    AravisCamera(const AravisCamera&) = delete;
    AravisCamera& operator=(const AravisCamera&) = delete;

    bool isOpen() const { return camera_ != nullptr; }
    bool controlLost() const { return control_lost_.load(); }
    const std::string& deviceId() const { return device_id_; }

    // Finds, opens and configures the camera and starts acquisition. On failure `error` says why.
    bool open(std::string& error) {
        close(false);
        control_lost_ = false;
        GError* e = nullptr;
        {
            std::lock_guard lock(discoveryMutex());
            std::string target;
            if (cam_.selector == Selector::Address) {
                target = cam_.id;  // Aravis opens a GigE Vision camera by IP without a broadcast
            } else {
                arv_update_device_list();
                const unsigned n = arv_get_n_devices();
                for (unsigned i = 0; i < n && target.empty(); ++i) {
                    const std::string have = cam_.selector == Selector::SerialNumber ? str(arv_get_device_serial_nbr(i))
                                                                                      : str(arv_get_device_id(i));
                    if (have == cam_.id) target = str(arv_get_device_id(i));
                }
                if (target.empty()) {
                    error = std::string("no camera with ") +
                            (cam_.selector == Selector::SerialNumber ? "serial number " : "device id ") + cam_.id +
                            " found (" + std::to_string(n) + " GenICam device(s) visible)";
                    return false;
                }
            }
            camera_ = arv_camera_new(target.c_str(), &e);
            if (!camera_) {
                error = takeError(e, "cannot open " + target);
                return false;
            }
        }
        device_ = arv_camera_get_device(camera_);
        device_id_ = str(arv_camera_get_vendor_name(camera_, nullptr)) + "-" +
                     str(arv_camera_get_device_serial_number(camera_, nullptr));
        lost_handler_ = g_signal_connect(device_, "control-lost", G_CALLBACK(&AravisCamera::onControlLost), this);
        if (!configure(error) || !startStream(error)) {
            close(true);
            return false;
        }
        return true;
    }

    // Tears down; `polite` stops acquisition on the camera first (skipped when it is gone).
    void close(bool polite) {
        if (!camera_) return;
        if (polite && !control_lost_) {
            arv_camera_stop_acquisition(camera_, nullptr);
        }
        if (stream_) {
            arv_stream_set_emit_signals(stream_, FALSE);
            g_object_unref(stream_);
            stream_ = nullptr;
        }
        if (lost_handler_ != 0) {
            g_signal_handler_disconnect(device_, lost_handler_);
            lost_handler_ = 0;
        }
        g_object_unref(camera_);
        camera_ = nullptr;
        device_ = nullptr;
    }

    // TriggerSoftware: one frame now (TriggerMode::Software).
    bool trigger(std::string& error) {
        GError* e = nullptr;
        arv_camera_software_trigger(camera_, &e);
        if (e) return (error = takeError(e, "sending TriggerSoftware"), false);
        return true;
    }

    enum class Pop { Frame, Timeout, Dropped };
    struct Raw {
        std::uint64_t frame_id = 0;
        std::int64_t device_ns = 0;
        std::int64_t system_delay_ns = 0;  // host reception start -> popped
        Clock::time_point arrival{};
        std::optional<Image> image;
    };

    Pop pop(std::chrono::microseconds timeout, Raw& out, std::string& why) {
        ArvBuffer* b = arv_stream_timeout_pop_buffer(stream_, static_cast<guint64>(std::max<std::int64_t>(0, timeout.count())));
        if (!b) return Pop::Timeout;
        out.arrival = Clock::now();
        const auto status = arv_buffer_get_status(b);
        Pop result = Pop::Dropped;
        if (status != ARV_BUFFER_STATUS_SUCCESS) {
            why = std::string("frame ") + std::to_string(arv_buffer_get_frame_id(b)) + " dropped: " + bufferStatusName(status);
        } else if (arv_buffer_get_payload_type(b) != ARV_BUFFER_PAYLOAD_TYPE_IMAGE &&
                   arv_buffer_get_payload_type(b) != ARV_BUFFER_PAYLOAD_TYPE_EXTENDED_CHUNK_DATA &&
                   arv_buffer_get_payload_type(b) != ARV_BUFFER_PAYLOAD_TYPE_CHUNK_DATA) {
            why = "frame " + std::to_string(arv_buffer_get_frame_id(b)) + " is not an image";
        } else {
            const auto format = sensorFormatFromPfnc(static_cast<std::uint32_t>(arv_buffer_get_image_pixel_format(b)));
            size_t size = 0;
            const void* data = arv_buffer_get_image_data(b, &size);
            if (!format) {
                why = "unsupported pixel format 0x" + std::to_string(arv_buffer_get_image_pixel_format(b));
            } else {
                out.image = convertImage(data, size, arv_buffer_get_image_width(b), arv_buffer_get_image_height(b), *format, &why);
                if (out.image) {
                    out.frame_id = arv_buffer_get_frame_id(b);
                    out.device_ns = static_cast<std::int64_t>(arv_buffer_get_timestamp(b));
                    out.system_delay_ns = std::max<std::int64_t>(
                        0, realtimeNs() - static_cast<std::int64_t>(arv_buffer_get_system_timestamp(b)));
                    result = Pop::Frame;
                }
            }
        }
        arv_stream_push_buffer(stream_, b);
        return result;
    }

private:
    static void onControlLost(ArvDevice*, gpointer self) { static_cast<AravisCamera*>(self)->control_lost_ = true; }

    bool feature(const char* name) { return arv_camera_is_feature_available(camera_, name, nullptr); }

    bool setString(const char* feature_name, const std::string& value, std::string& error, bool required = true) {
        GError* e = nullptr;
        if (!feature(feature_name)) {
            if (required) error = std::string("the camera has no feature ") + feature_name;
            return !required;
        }
        // Name the values the camera offers when it refuses ours.
        if (!arv_camera_is_enumeration_entry_available(camera_, feature_name, value.c_str(), nullptr)) {
            guint n = 0;
            const char** entries = arv_camera_dup_available_enumerations_as_strings(camera_, feature_name, &n, nullptr);
            std::string offered;
            for (guint i = 0; entries && i < n; ++i) offered += (offered.empty() ? "" : ", ") + str(entries[i]);
            g_free(entries);
            if (!offered.empty()) {
                error = std::string(feature_name) + " " + value + " is not offered by the camera (it offers: " + offered + ")";
                return false;
            }
        }
        arv_camera_set_string(camera_, feature_name, value.c_str(), &e);
        if (e) {
            error = takeError(e, std::string("setting ") + feature_name + " to " + value);
            return false;
        }
        return true;
    }

    bool configure(std::string& error) {
        GError* e = nullptr;
        arv_camera_stop_acquisition(camera_, nullptr);
        arv_camera_set_acquisition_mode(camera_, ARV_ACQUISITION_MODE_CONTINUOUS, &e);
        if (e) return (error = takeError(e, "setting AcquisitionMode Continuous"), false);
        if (!setString("PixelFormat", std::string(genicamName(rig_.pixel_format)), error)) return false;

        if (const auto exposure = cam_.exposure_us ? cam_.exposure_us : rig_.exposure_us) {
            if (feature("ExposureAuto")) setString("ExposureAuto", "Off", error, false);
            arv_camera_set_exposure_time(camera_, *exposure, &e);
            if (e) return (error = takeError(e, "setting ExposureTime"), false);
        }
        if (const auto gain = cam_.gain_db ? cam_.gain_db : rig_.gain_db) {
            if (feature("GainAuto")) setString("GainAuto", "Off", error, false);
            arv_camera_set_gain(camera_, *gain, &e);
            if (e) return (error = takeError(e, "setting Gain"), false);
        }

        arv_camera_clear_triggers(camera_, &e);
        if (e) g_clear_error(&e);  // cameras without triggers
        if (rig_.trigger == TriggerMode::FreeRun) {
            arv_camera_set_frame_rate(camera_, rig_.rate_hz, &e);
            if (e) return (error = takeError(e, "setting AcquisitionFrameRate"), false);
        } else {
            if (feature("AcquisitionFrameRateEnable")) {
                arv_camera_set_boolean(camera_, "AcquisitionFrameRateEnable", FALSE, &e);
                if (e) g_clear_error(&e);
            }
            if (!setString("TriggerSelector", "FrameStart", error)) return false;
            if (!setString("TriggerMode", "On", error)) return false;
            if (rig_.trigger == TriggerMode::Software) {
                if (!setString("TriggerSource", "Software", error)) return false;
            } else {
                if (!setString("TriggerSource", cam_.trigger_source.value_or(rig_.trigger_source), error)) return false;
                // A camera without TriggerActivation triggers on the rising edge.
                if (!setString("TriggerActivation", rig_.trigger_activation, error, rig_.trigger_activation != "RisingEdge"))
                    return false;
            }
        }
        if (rig_.packet_size && arv_camera_is_gv_device(camera_)) {
            arv_camera_gv_set_packet_size(camera_, *rig_.packet_size, &e);
            if (e) return (error = takeError(e, "setting GevSCPSPacketSize"), false);
        }
        if (!rig_.features.empty()) {
            arv_device_set_features_from_string(device_, rig_.features.c_str(), &e);
            if (e) return (error = takeError(e, "setting features \"" + rig_.features + "\""), false);
        }
        return true;
    }

    bool startStream(std::string& error) {
        GError* e = nullptr;
        stream_ = arv_camera_create_stream(camera_, nullptr, nullptr, &e);
        if (!stream_) return (error = takeError(e, "cannot create the stream"), false);
        if (ARV_IS_GV_STREAM(stream_)) {
            g_object_set(stream_, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_AUTO, nullptr);
        }
        const guint payload = arv_camera_get_payload(camera_, &e);
        if (e) return (error = takeError(e, "reading PayloadSize"), false);
        for (int i = 0; i < rig_.bufferCount(); ++i) arv_stream_push_buffer(stream_, arv_buffer_new_allocate(payload));
        arv_camera_start_acquisition(camera_, &e);
        if (e) return (error = takeError(e, "starting acquisition"), false);
        return true;
    }

    CameraSettings cam_;
    const RigSettings& rig_;
    ArvCamera* camera_ = nullptr;
    ArvDevice* device_ = nullptr;
    ArvStream* stream_ = nullptr;
    gulong lost_handler_ = 0;
    std::atomic<bool> control_lost_{false};
    std::string device_id_;
};

}  // namespace

std::vector<DeviceInfo> listDevices() {
    std::lock_guard lock(discoveryMutex());
    arv_update_device_list();
    std::vector<DeviceInfo> out;
    for (unsigned i = 0; i < arv_get_n_devices(); ++i) {
        out.push_back({str(arv_get_device_id(i)), str(arv_get_device_vendor(i)), str(arv_get_device_model(i)),
                       str(arv_get_device_serial_nbr(i)), str(arv_get_device_address(i)), str(arv_get_device_protocol(i))});
    }
    return out;
}

struct CameraRig::Impl {
    struct PerCamera {
        CameraSettings settings;
        std::thread thread;
        // Guarded by Impl::mutex:
        CameraStatistics stats;
        Clock::time_point last_frame{};
        double latency_sum_ms = 0.0;
        std::uint64_t latency_count = 0;
        ClockMapper clock;
    };

    explicit Impl(RigSettings s)
        : settings(std::move(s)),
          assembler(settings.assemblerSettings()),
          shared_clock(128, maxClockStepNs() / static_cast<std::int64_t>(4 * std::max<std::size_t>(1, settings.cameras.size())), 8) {
        cams.resize(settings.cameras.size());
        for (std::size_t k = 0; k < cams.size(); ++k) {
            cams[k].clock = ClockMapper(128, maxClockStepNs(), 8);
            cams[k].settings = settings.cameras[k];
            cams[k].stats.name = settings.cameras[k].name;
            cams[k].stats.state = "stopped";
        }
    }

    // A quarter of the grouping tolerance per frame of a camera: frames of one trigger stay within it.
    // A clock shared by all cameras sees frames of several triggers interleaved, so it moves less.
    std::int64_t maxClockStepNs() const { return static_cast<std::int64_t>(settings.tolerance_ms * 1e6 / 4.0); }
    void run(std::size_t k);
    void markLost(std::size_t k, const std::string& reason, Clock::time_point& lost_at);
    bool sleepInterruptible(std::chrono::milliseconds d) {
        std::unique_lock lock(mutex);
        return !stop_cv.wait_for(lock, d, [&] { return !running.load(); });
    }

    RigSettings settings;
    mutable std::mutex mutex;
    std::condition_variable ready_cv;  // a set is ready or the online cameras changed
    std::condition_variable stop_cv;
    TripletAssembler assembler;
    ClockMapper shared_clock;
    std::vector<PerCamera> cams;
    std::atomic<bool> running{false};
    Clock::time_point started{};
    std::uint64_t sets_delivered = 0;
};

void CameraRig::Impl::markLost(std::size_t k, const std::string& reason, Clock::time_point& lost_at) {
    std::lock_guard lock(mutex);
    assembler.setOnline(k, false, reason);
    cams[k].stats.state = "reconnecting";
    cams[k].stats.last_error = reason;
    cams[k].clock.reset();
    lost_at = Clock::now();
    ready_cv.notify_all();
}

void CameraRig::Impl::run(std::size_t k) {
    AravisCamera camera(cams[k].settings, settings);
    const auto stall = std::chrono::duration<double, std::milli>(settings.stallTimeoutMs());
    const auto retry = std::chrono::milliseconds(static_cast<long long>(settings.reconnect_interval_ms));
    bool was_lost = false;  // lost, and not streaming again yet
    Clock::time_point lost_at{};
    bool awaiting_first_frame = false;
    const bool software_trigger = settings.trigger == TriggerMode::Software;
    auto next_trigger = nextTriggerSlot(SystemClock::now(), settings.rate_hz);
    while (running) {
        if (!camera.isOpen()) {
            std::string error;
            const bool ok = camera.open(error);
            {
            std::lock_guard lock(mutex);
            if (!ok) {
                ++cams[k].stats.connect_failures;
                cams[k].stats.last_error = error;
                assembler.setOnline(k, false, error);
            } else {
                ++cams[k].stats.connects;
                if (was_lost) ++cams[k].stats.reconnects;
                cams[k].stats.device = camera.deviceId();
                cams[k].stats.state = "streaming";
                cams[k].last_frame = Clock::now();
                cams[k].clock.reset();
                assembler.setOnline(k, true);
                awaiting_first_frame = true;
            }
            ready_cv.notify_all();
            }
            if (!ok) {
                if (!sleepInterruptible(retry)) break;
                continue;
            }
        }
        std::chrono::microseconds wait = std::chrono::milliseconds(100);
        if (software_trigger) {
            if (const auto t = SystemClock::now(); t >= next_trigger) {
                std::string error;
                if (!camera.trigger(error)) {
                    std::lock_guard lock(mutex);
                    cams[k].stats.last_error = error;
                }
                next_trigger = nextTriggerSlot(t, settings.rate_hz);
            }
            wait = std::min(wait, std::chrono::duration_cast<std::chrono::microseconds>(next_trigger - SystemClock::now()));
        }
        AravisCamera::Raw raw;
        std::string why;
        const auto r = camera.pop(wait, raw, why);
        const auto now = Clock::now();
        if (r == AravisCamera::Pop::Frame) {
            std::lock_guard lock(mutex);
            auto& pc = cams[k];
            Clock::time_point time;
            switch (settings.timestamps) {
                case TimestampSource::Device: time = pc.clock.map(raw.device_ns, raw.arrival); break;
                case TimestampSource::Shared: time = shared_clock.map(raw.device_ns, raw.arrival); break;
                case TimestampSource::Host:
                    time = raw.arrival - std::chrono::nanoseconds(raw.system_delay_ns);
                    break;
            }
            ++pc.stats.frames_received;
            pc.last_frame = now;
            if (awaiting_first_frame) {
                awaiting_first_frame = false;
                if (was_lost) {
                    pc.stats.last_outage_s = std::chrono::duration<double>(now - lost_at).count();
                    was_lost = false;
                }
            }
            assembler.push({k, raw.frame_id, time, raw.arrival, std::move(*raw.image)});
            ready_cv.notify_all();
            continue;
        }
        if (r == AravisCamera::Pop::Dropped) {
            std::lock_guard lock(mutex);
            ++cams[k].stats.frames_dropped;
            cams[k].stats.last_error = why;
            cams[k].last_frame = now;  // the camera is alive
            continue;
        }
        // Timeout: lost when the device says so, or silent while another camera streams.
        std::string reason;
        if (camera.controlLost()) {
            reason = "control of the camera lost (unplugged, powered off or the link is down)";
        } else {
            std::lock_guard lock(mutex);
            if (msSince(cams[k].last_frame, now) > stall.count()) {
                for (std::size_t j = 0; j < cams.size(); ++j) {
                    if (j != k && assembler.online(j) && msSince(cams[j].last_frame, now) < 0.5 * stall.count()) {
                        reason = "no frame for " + std::to_string(static_cast<int>(msSince(cams[k].last_frame, now))) +
                                 " ms while camera " + cams[j].settings.name + " streams";
                        break;
                    }
                }
            }
        }
        if (!reason.empty()) {
            Clock::time_point when{};
            markLost(k, reason, when);
            if (!was_lost) lost_at = when;
            was_lost = true;
            camera.close(!camera.controlLost());
            if (!sleepInterruptible(retry)) break;
        }
    }
    camera.close(true);
    std::lock_guard lock(mutex);
    assembler.setOnline(k, false, "stopped");
    cams[k].stats.state = "stopped";
}

CameraRig::CameraRig(RigSettings settings) : impl_(std::make_unique<Impl>(std::move(settings))) {}

CameraRig::~CameraRig() { stop(); }

const RigSettings& CameraRig::settings() const { return impl_->settings; }

std::vector<std::string> CameraRig::cameraNames() const { return impl_->assembler.settings().cameras; }

bool CameraRig::running() const { return impl_->running; }

void CameraRig::start() {
    if (impl_->running) return;
    {
        std::lock_guard lock(impl_->mutex);
        impl_->assembler.reset();
        for (std::size_t k = 0; k < impl_->cams.size(); ++k) {
            impl_->assembler.setOnline(k, false, "connecting");
            impl_->cams[k].stats.state = "connecting";
        }
        impl_->started = Clock::now();
    }
    impl_->running = true;
    for (std::size_t k = 0; k < impl_->cams.size(); ++k) impl_->cams[k].thread = std::thread([this, k] { impl_->run(k); });
}

void CameraRig::stop() {
    if (!impl_->running.exchange(false)) return;
    {
        std::lock_guard lock(impl_->mutex);
        impl_->stop_cv.notify_all();
        impl_->ready_cv.notify_all();
    }
    for (auto& c : impl_->cams)
        if (c.thread.joinable()) c.thread.join();
}

std::optional<FrameSet> CameraRig::grab(std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    std::unique_lock lock(impl_->mutex);
    auto& a = impl_->assembler;
    while (true) {
        a.poll(Clock::now());
        if (auto set = a.pop()) {
            const auto now = Clock::now();
            ++impl_->sets_delivered;
            for (std::size_t k = 0; k < impl_->cams.size(); ++k) {
                auto& pc = impl_->cams[k];
                const auto it = set->cameras.find(pc.settings.name);
                if (it == set->cameras.end() || !it->second.image) continue;
                const double lat = msSince(it->second.timestamp.time, now);
                pc.latency_sum_ms += lat;
                ++pc.latency_count;
                pc.stats.latency_ms_max = std::max(pc.stats.latency_ms_max, lat);
            }
            return set;
        }
        const auto now = Clock::now();
        if (now >= deadline || !impl_->running) break;
        auto until = deadline;
        if (const auto d = a.nextDeadline()) until = std::min(until, std::max(*d, now + std::chrono::milliseconds(1)));
        impl_->ready_cv.wait_until(lock, until);
    }
    if (!impl_->running) {
        lock.unlock();
        std::this_thread::sleep_until(deadline);  // stopped: no frames, but keep the caller's pace
    }
    return std::nullopt;
}

RigStatistics CameraRig::statistics() const {
    std::lock_guard lock(impl_->mutex);
    RigStatistics s;
    const auto& c = impl_->assembler.counters();
    s.uptime_s = impl_->running ? std::chrono::duration<double>(Clock::now() - impl_->started).count() : 0.0;
    s.sets_delivered = impl_->sets_delivered;
    s.sets_complete = c.sets_complete;
    s.sets_incomplete = c.sets_incomplete;
    s.sets_dropped = c.sets_dropped;
    s.sets_overflowed = c.sets_overflowed;
    for (std::size_t k = 0; k < impl_->cams.size(); ++k) {
        CameraStatistics cs = impl_->cams[k].stats;
        const auto& ac = c.cameras[k];
        cs.frames_delivered = ac.delivered;
        cs.frames_missed = ac.missed;
        cs.frames_discarded = ac.discarded;
        cs.id_resyncs = ac.id_resyncs;
        cs.skew_ms_mean = ac.skew_count ? ac.skew_ms_sum / static_cast<double>(ac.skew_count) : 0.0;
        cs.skew_ms_max = ac.skew_ms_max;
        const auto& pc = impl_->cams[k];
        cs.latency_ms_mean = pc.latency_count ? pc.latency_sum_ms / static_cast<double>(pc.latency_count) : 0.0;
        s.cameras.push_back(std::move(cs));
    }
    return s;
}

}  // namespace trident::genicam
