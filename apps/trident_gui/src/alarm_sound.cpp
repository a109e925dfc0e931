#include "alarm_sound.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <unistd.h>

#ifdef TRIDENT_GUI_HAVE_MULTIMEDIA
#include <QSoundEffect>
#include <QUrl>
#endif

namespace trident::gui {

namespace {

void put16(std::ofstream& out, std::uint16_t v) {
    const std::array<char, 2> b = {static_cast<char>(v & 0xff), static_cast<char>(v >> 8)};
    out.write(b.data(), 2);
}

void put32(std::ofstream& out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.put(static_cast<char>((v >> (8 * i)) & 0xff));
}

std::uint32_t get32(const unsigned char* p) {
    return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
           static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

std::uint16_t get16(const unsigned char* p) { return static_cast<std::uint16_t>(p[0] | p[1] << 8); }

// A player that never plays and says why.
class SilentPlayer final : public SoundPlayer {
public:
    explicit SilentPlayer(std::string why) : why_(std::move(why)) {}
    void start() override {}
    void stop() override {}
    bool playing() const override { return false; }
    std::string error() const override { return why_; }

private:
    std::string why_;
};

#ifdef TRIDENT_GUI_HAVE_MULTIMEDIA
class SoundEffectPlayer final : public SoundPlayer {
public:
    SoundEffectPlayer(const std::filesystem::path& file, double volume) : file_(file) {
        effect_.setSource(QUrl::fromLocalFile(QString::fromStdString(file.string())));
        effect_.setLoopCount(QSoundEffect::Infinite);
        effect_.setVolume(volume);
    }
    ~SoundEffectPlayer() override { effect_.stop(); }
    void start() override {
        started_ = true;
        effect_.play();
    }
    void stop() override {
        started_ = false;
        effect_.stop();
    }
    bool playing() const override { return started_; }
    std::string error() const override {
        if (effect_.status() == QSoundEffect::Error) {
            return "cannot play " + file_.string() + " (Qt Multimedia refused it, or there is no audio output)";
        }
        return {};
    }

private:
    std::filesystem::path file_;
    QSoundEffect effect_;
    bool started_ = false;
};
#endif

}  // namespace

void writeAlarmTone(const std::filesystem::path& file) {
    constexpr std::uint32_t kRate = 22050;
    std::vector<std::int16_t> samples;
    // Two beeps of 0.2 s (880 Hz, then 660 Hz) with 0.1 s pauses: 0.6 s, looped by the player.
    for (const double hz : {880.0, 660.0}) {
        for (std::uint32_t i = 0; i < kRate / 5; ++i) {
            const double t = static_cast<double>(i) / kRate;
            const double envelope = std::min(1.0, std::min(t, 0.2 - t) / 0.01);  // 10 ms ramps: no clicks
            samples.push_back(static_cast<std::int16_t>(12000.0 * envelope * std::sin(2.0 * std::numbers::pi * hz * t)));
        }
        samples.insert(samples.end(), kRate / 10, 0);
    }
    std::ofstream out(file, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + file.string());
    const auto bytes = static_cast<std::uint32_t>(samples.size() * sizeof(std::int16_t));
    out.write("RIFF", 4);
    put32(out, 36 + bytes);
    out.write("WAVEfmt ", 8);
    put32(out, 16);
    put16(out, 1);  // PCM
    put16(out, 1);  // mono
    put32(out, kRate);
    put32(out, kRate * 2);
    put16(out, 2);
    put16(out, 16);
    out.write("data", 4);
    put32(out, bytes);
    for (const auto s : samples) put16(out, static_cast<std::uint16_t>(s));
    if (!out) throw std::runtime_error("cannot write " + file.string());
}

std::string checkWavFile(const std::filesystem::path& file) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) return "alarm sound " + file.string() + ": no such file";
    std::ifstream in(file, std::ios::binary);
    std::array<unsigned char, 36> h{};
    if (!in.read(reinterpret_cast<char*>(h.data()), static_cast<std::streamsize>(h.size()))) {
        return "alarm sound " + file.string() + ": too short for a WAV file";
    }
    if (std::string(reinterpret_cast<const char*>(h.data()), 4) != "RIFF" ||
        std::string(reinterpret_cast<const char*>(h.data()) + 8, 8) != "WAVEfmt ") {
        return "alarm sound " + file.string() + ": not a WAV file (expected a RIFF/WAVE header)";
    }
    const std::uint16_t format = get16(&h[20]), channels = get16(&h[22]), bits = get16(&h[34]);
    const std::uint32_t rate = get32(&h[24]);
    if (format != 1 || channels < 1 || channels > 2 || (bits != 8 && bits != 16) || rate < 8000 || rate > 96000) {
        return "alarm sound " + file.string() + ": expected 8- or 16-bit PCM, mono or stereo, 8-96 kHz (format " +
               std::to_string(format) + ", " + std::to_string(channels) + " channels, " + std::to_string(bits) +
               " bits, " + std::to_string(rate) + " Hz)";
    }
    return {};
}

std::unique_ptr<SoundPlayer> makeSoundEffectPlayer(const std::filesystem::path& file, double volume) {
#ifdef TRIDENT_GUI_HAVE_MULTIMEDIA
    return std::make_unique<SoundEffectPlayer>(file, volume);
#else
    (void)volume;
    return std::make_unique<SilentPlayer>("cannot play " + file.string() + ": trident-gui was built without Qt Multimedia");
#endif
}

AlarmSound::AlarmSound(const kernel::GuiSettings& settings) {
    if (!settings.alarm_sound) return;
    configured_ = true;
    if (*settings.alarm_sound == "tone") {
        file_ = std::filesystem::temp_directory_path() / ("trident-gui-alarm-" + std::to_string(getpid()) + ".wav");
        try {
            writeAlarmTone(file_);
            generated_ = true;
        } catch (const std::exception& e) {
            file_error_ = std::string("alarm tone: ") + e.what();
        }
    } else {
        file_ = *settings.alarm_sound;
    }
    if (file_error_.empty()) file_error_ = checkWavFile(file_);
    player_ = file_error_.empty() ? makeSoundEffectPlayer(file_, settings.alarm_volume)
                                  : std::make_unique<SilentPlayer>(file_error_);
}

AlarmSound::~AlarmSound() {
    player_.reset();
    if (generated_) {
        std::error_code ec;
        std::filesystem::remove(file_, ec);
    }
}

std::string AlarmSound::error() const {
    if (!configured_) return {};
    if (!file_error_.empty()) return file_error_;
    return player_ ? player_->error() : std::string();
}

void AlarmSound::setPlayer(std::unique_ptr<SoundPlayer> player) {
    if (player_) player_->stop();
    player_ = std::move(player);
    configured_ = configured_ || player_ != nullptr;
    if (player_ && active_) player_->start();
}

void AlarmSound::setActive(bool active) {
    if (active == active_) return;
    active_ = active;
    if (!player_) return;
    if (active) {
        player_->start();
    } else {
        player_->stop();
    }
}

}  // namespace trident::gui
