#pragma once
// 4. Register patient: the site's registration method; the tube's fiducials (and landmarks picked in the
// image) collected one by one (a recording while the tip rests on the selected one, or a live touch); with a
// trace method, the teeth traced with the tip (the touched points are its coarse start); the fit's quality,
// a check at a landmark not used; accept.
#include <array>
#include <optional>

#include "steps/step.hpp"
#include "trident/gui/live_touches.hpp"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QTableWidget;

namespace trident::gui {

class RegisterStep : public StepWidget {
public:
    RegisterStep(StepContext& context, QWidget* parent = nullptr);
    // Lists the site's methods (once the case is open), then shows the case's.
    void listMethods();
    void showCaseMethod();
    void caseChanged(CaseChange what) override;
    // Finishes a collection or a landmark check once recorded; in front, follows the live touch.
    void refresh(const TrackingSnapshot& snap, bool in_front) override;

    // The selected fiducial's row (-1: none) and the verification landmark (image frame, mm).
    int selectedFiducial() const;
    Eigen::Vector3d landmarkMm() const;

private:
    void collect();
    void forget();
    void touchLandmark();
    void finishCollecting();
    void finishVerifying();
    void updateLiveTouch(const TrackingSnapshot& snap);
    void showRegistration();
    void listPoints();    // the table's rows: the registration's image points
    void addLandmark();   // the landmark box's point, appended to the table
    void toggleTrace();   // starts a trace recording, or stops it and registers from it
    void showMethodKind();


    QComboBox* method_ = nullptr;  // the site's point registration methods
    QTableWidget* fiducials_ = nullptr;
    QCheckBox* auto_collect_ = nullptr;  // a live touch collects the selected fiducial
    QLabel* touch_ = nullptr;            // the live touch: in progress, taken
    QLabel* registration_ = nullptr;
    std::array<QDoubleSpinBox*, 3> landmark_{};  // verification landmark, image frame
    QLabel* verification_ = nullptr;
    QPushButton* trace_button_ = nullptr;
    QLabel* trace_ = nullptr;                    // trace methods: the trace's points, or the recording's frames
    bool tracing_ = false;
    std::optional<std::size_t> collecting_;      // the fiducial being recorded
    std::optional<Eigen::Vector3d> verifying_;   // the landmark being touched (image frame)
    LiveTouches live_touches_;
    double touch_armed_after_s_ = 0.0;  // touches begun before this (live-touch clock) collect nothing
};

}  // namespace trident::gui
