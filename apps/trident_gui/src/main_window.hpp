#pragma once
// The main window: the workflow panel (the steps and their pages, the QA console on QA sites), the 3D view,
// the three slices, the target view and the status panel. Each step's page is its own widget (steps/); the
// window shows one at a time and passes the case's changes to the views and the pages. A timer pulls the
// tracking snapshot (never blocking the tracking thread) and updates only what changed.
#include <QMainWindow>
#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "alarm_sound.hpp"
#include "display_meter.hpp"
#include "panels.hpp"
#include "steps/step.hpp"
#include "trident/gui/case_model.hpp"
#include "trident/gui/qa_driver.hpp"
#include "trident/gui/tracking_service.hpp"
#include "views.hpp"

class QLabel;
class QListWidget;
class QStackedWidget;

namespace trident::gui {

class CalibrateInstrumentStep;
class RegisterStep;
class NavigateStep;

class MainWindow : public QMainWindow {
public:
    MainWindow(std::unique_ptr<TrackingService> tracking, const std::filesystem::path& case_dir,
               QWidget* parent = nullptr);
    ~MainWindow() override;

    TrackingService& tracking() { return *tracking_; }
    CaseModel* caseModel() { return case_.get(); }
    QaDriver* qa() { return qa_ ? &*qa_ : nullptr; }
    View3D* view3d() { return views_.view3d; }
    SliceView* slice(int i) { return views_.slices[static_cast<std::size_t>(i)]; }
    TargetView* targetView() { return views_.target; }
    PanoramicView* panoramicView() { return views_.panoramic; }
    StatusPanel* statusPanel() { return views_.status; }

    void showStep(navigation::Step step);
    navigation::Step currentStep() const { return current_; }
    // Shows a message for the user in the workflow panel (errors in red).
    void say(const QString& text, bool error = false);
    QString lastMessage() const { return last_message_; }
    bool saveScreenshot(const std::filesystem::path& file);
    void setScreenshotDir(const std::filesystem::path& dir) { screenshot_dir_ = dir; }
    // Display frames per second over the last second: 3D renders that reached the screen.
    double displayFps() const { return meter_.fps(); }
    int displayFrames() const { return meter_.frames(); }
    // Latency to the screen: from a frame's capture to the 3D render that drew its pose (ms); the mean over the
    // last second (-1: none), and every sample since the last clear (benchmarks).
    double screenLatencyMs() const { return meter_.latencyMs(); }
    const std::vector<double>& screenLatencySamples() const { return meter_.latencySamples(); }
    // Capture -> processed by the tracking thread, for the same frames.
    const std::vector<double>& trackingLatencySamples() const { return meter_.trackingLatencySamples(); }
    void clearLatencySamples() { meter_.clearSamples(); }
    // The alarm sound (silent unless the site configures one); active while a navigation alarm is.
    AlarmSound& alarmSound() { return *alarm_sound_; }
    void refresh();

    // Benchmarks: makes a phantom case ready to navigate through the model and the QA driver (no widgets).
    bool qaPrepareNavigation(const std::filesystem::path& phantom_dir, std::string* error);

private:
    class Wiring;  // the steps' StepContext
    void buildUi();
    QWidget* buildViews(QWidget* parent);
    StepWidget* page(navigation::Step step) const { return steps_[static_cast<std::size_t>(step)]; }
    void refreshSteps();
    void stepDone(navigation::Step step);
    void caseChanged(CaseChange what);
    void showInViews(CaseChange what);
    void soundAlarm(const TrackingSnapshot& snap);
    std::optional<DrillPose> drillInImage(const TrackingSnapshot& snap);
    void followTip(const std::optional<DrillPose>& drill);
    void waitFrames(int frames);

    std::unique_ptr<TrackingService> tracking_;
    std::unique_ptr<CaseModel> case_;
    std::optional<QaDriver> qa_;
    std::unique_ptr<Wiring> wiring_;
    std::shared_ptr<VtkVolume> volume_;
    SharedViews views_;
    QLabel* message_ = nullptr;
    QListWidget* step_list_ = nullptr;
    QStackedWidget* pages_stack_ = nullptr;
    std::array<StepWidget*, std::size(navigation::kAllSteps)> steps_{};  // in the order of navigation::Step
    CalibrateInstrumentStep* calibrate_ = nullptr;
    RegisterStep* register_ = nullptr;
    NavigateStep* navigate_ = nullptr;
    std::unique_ptr<AlarmSound> alarm_sound_;
    DisplayMeter meter_;
    bool was_running_ = false;
    std::string sound_error_said_;
    std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> slice_tip_;  // tip and axis the slices show
    navigation::Step current_ = navigation::Step::LOAD_IMAGE;
    QString last_message_;
    std::filesystem::path screenshot_dir_;
    int screenshots_ = 0;
    std::uint64_t event_seq_ = 0;
    int status_tick_ = 0;
};

}  // namespace trident::gui
