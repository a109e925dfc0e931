#pragma once
// The main window: workflow panel (steps and their pages, QA console on QA sites), the 3D view, the
// three slices, the target view and the status panel. A timer pulls the tracking snapshot (never
// blocking the tracking thread) and updates only what changed.
#include <QElapsedTimer>
#include <QMainWindow>
#include <deque>
#include <filesystem>
#include <memory>
#include <vector>
#include <optional>

#include "alarm_sound.hpp"
#include "panels.hpp"
#include "trident/gui/case_model.hpp"
#include "trident/gui/live_touches.hpp"
#include "trident/gui/qa_driver.hpp"
#include "trident/gui/tracking_service.hpp"
#include "views.hpp"

class QLabel;
class QListWidget;
class QStackedWidget;

namespace trident::gui {

class MainWindow : public QMainWindow {
public:
    MainWindow(std::unique_ptr<TrackingService> tracking, const std::filesystem::path& case_dir,
               QWidget* parent = nullptr);
    ~MainWindow() override;

    TrackingService& tracking() { return *tracking_; }
    CaseModel* caseModel() { return case_.get(); }
    QaDriver* qa() { return qa_ ? &*qa_ : nullptr; }
    View3D* view3d() { return view3d_; }
    SliceView* slice(int i) { return slices_[static_cast<std::size_t>(i)]; }
    TargetView* targetView() { return target_; }
    PanoramicView* panoramicView() { return panoramic_; }
    StatusPanel* statusPanel() { return status_; }

    void showStep(navigation::Step step);
    navigation::Step currentStep() const { return current_; }
    // Shows a message for the user in the workflow panel (errors in red).
    void say(const QString& text, bool error = false);
    QString lastMessage() const { return last_message_; }
    bool saveScreenshot(const std::filesystem::path& file);
    void setScreenshotDir(const std::filesystem::path& dir) { screenshot_dir_ = dir; }
    // Display frames per second over the last second: 3D renders that reached the screen.
    double displayFps() const;
    int displayFrames() const { return display_frames_; }
    // Latency to the screen: from a frame's capture to the 3D render that drew its pose (ms); the mean over the
    // last second (-1: none), and every sample since the last clear (benchmarks).
    double screenLatencyMs() const;
    const std::vector<double>& screenLatencySamples() const { return latency_samples_; }
    // Capture -> processed by the tracking thread, for the same frames.
    const std::vector<double>& trackingLatencySamples() const { return tracking_latency_samples_; }
    void clearLatencySamples() {
        latency_samples_.clear();
        tracking_latency_samples_.clear();
    }
    // The alarm sound (silent unless the site configures one); active while a navigation alarm is.
    AlarmSound& alarmSound() { return *alarm_sound_; }
    void refresh();

    // Benchmarks: makes a phantom case ready to navigate through the model and the QA driver (no widgets).
    bool qaPrepareNavigation(const std::filesystem::path& phantom_dir, std::string* error);

private:
    struct Pages;
    void buildUi();
    void refreshSteps();
    void onImageLoaded();
    void onPlanChanged();
    void onInstrumentChanged();
    void onRegistrationChanged();
    void updateLiveTouch(const TrackingSnapshot& snap);
    void startNavigation();
    void finishNavigation();
    void showVerification();
    const ToolDefinition* instrumentTool() const;
    double mountedLength() const;
    void stepDone(navigation::Step step);
    void waitFrames(int frames);

    std::unique_ptr<TrackingService> tracking_;
    std::unique_ptr<CaseModel> case_;
    std::optional<QaDriver> qa_;
    std::shared_ptr<VtkVolume> volume_;
    View3D* view3d_ = nullptr;
    std::array<SliceView*, 3> slices_{};
    TargetView* target_ = nullptr;
    PanoramicView* panoramic_ = nullptr;
    StatusPanel* status_ = nullptr;
    QLabel* message_ = nullptr;
    QListWidget* step_list_ = nullptr;
    QStackedWidget* pages_stack_ = nullptr;
    std::unique_ptr<Pages> pages_;
    std::unique_ptr<AlarmSound> alarm_sound_;
    bool was_running_ = false;
    std::string sound_error_said_;
    std::deque<std::pair<qint64, double>> screen_latency_;
    std::vector<double> latency_samples_, tracking_latency_samples_;
    // The frame whose pose the last render drew (capture time, tracking latency), until it is on screen.
    std::optional<std::pair<SteadyClock::time_point, double>> drawn_frame_;
    std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> slice_tip_;  // tip and axis the slices show
    navigation::Step current_ = navigation::Step::LOAD_IMAGE;
    QString last_message_;
    std::filesystem::path screenshot_dir_;
    int screenshots_ = 0;
    std::deque<qint64> render_times_;
    QElapsedTimer clock_;
    int display_frames_ = 0;
    std::uint64_t event_seq_ = 0;
    int status_tick_ = 0;
    // Collection state.
    bool pivot_recording_ = false;
    std::optional<std::size_t> collecting_;
    std::optional<Eigen::Vector3d> verifying_;  // the landmark being touched (image frame)
    std::unique_ptr<LiveTouches> live_touches_;  // the Register step's touches, from the snapshots
    double touch_armed_after_s_ = 0.0;           // touches begun before this (live-touch clock) collect nothing
    bool click_sets_apex_ = false;
};

}  // namespace trident::gui
