#pragma once
// The alarm sound of the clinical app: where the site configures one ("gui": {"alarm_sound": FILE.wav or
// "tone", "alarm_volume": 0..1}), it plays in a loop while a navigation alarm is active and stops when the
// alarm clears. The default player is a QSoundEffect (Qt 5 Multimedia); the player is injectable so that
// tests run without a sound card. A missing or unplayable file is a message for the user, never a crash.
#include <filesystem>
#include <memory>
#include <string>

#include "trident/kernel/site_config.hpp"

namespace trident::gui {

class SoundPlayer {
public:
    virtual ~SoundPlayer() = default;
    virtual void start() = 0;  // loops until stop()
    virtual void stop() = 0;
    virtual bool playing() const = 0;  // started and not stopped
    // Empty while the sound can play; else why not (for the user).
    virtual std::string error() const = 0;
};

// Writes a two-tone beep (880 / 660 Hz, 0.6 s, 16-bit PCM mono, 22050 Hz) as a WAV file.
void writeAlarmTone(const std::filesystem::path& file);
// Empty when `file` is a readable PCM WAV file; else a message that names the file and the problem.
std::string checkWavFile(const std::filesystem::path& file);
// A QSoundEffect playing `file` in a loop at `volume` (0..1). Without Qt Multimedia at build time, a
// player whose error() says so.
std::unique_ptr<SoundPlayer> makeSoundEffectPlayer(const std::filesystem::path& file, double volume);

class AlarmSound {
public:
    // From the site's settings; "tone" writes its WAV file into the temporary folder (removed on exit).
    explicit AlarmSound(const kernel::GuiSettings& settings);
    ~AlarmSound();
    AlarmSound(const AlarmSound&) = delete;
    AlarmSound& operator=(const AlarmSound&) = delete;

    bool configured() const { return configured_; }
    const std::filesystem::path& file() const { return file_; }
    // Configured but not playable: why (the file's check, then the player's own error). Empty otherwise.
    std::string error() const;
    // Replaces the player (tests inject one; the alarm state carries over).
    void setPlayer(std::unique_ptr<SoundPlayer> player);
    SoundPlayer* player() { return player_.get(); }
    // Starts or stops the sound when the alarm state changes.
    void setActive(bool active);
    bool active() const { return active_; }
    bool playing() const { return player_ && player_->playing(); }

private:
    bool configured_ = false, active_ = false, generated_ = false;
    std::filesystem::path file_;
    std::string file_error_;
    std::unique_ptr<SoundPlayer> player_;
};

}  // namespace trident::gui
