#pragma once
// 3. Calibrate instrument: a pivot of the mounted drill's tip (its axis from the tool file), or the axis and
// drill from the pivots of a short and a long ball drill (paper eqs. 14-23), or an instrument file; accept.
#include "steps/step.hpp"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QProgressBar;
class QPushButton;

namespace trident::gui {

class CalibrateInstrumentStep : public StepWidget {
public:
    CalibrateInstrumentStep(StepContext& context, QWidget* parent = nullptr);
    void caseChanged(CaseChange what) override;
    // The pivot's progress while recording.
    void refresh(const TrackingSnapshot& snap, bool in_front) override;

    // The ball drills' lengths (l1, l2) and the mounted drill's (l3: the surgery drill, or the long one), mm.
    double shortLengthMm() const;
    double longLengthMm() const;
    double mountedLengthMm() const;

private:
    void startPivot();
    void stopPivot();
    void calibrateAxisAndDrill();
    void loadInstrumentFile();
    const ToolDefinition* instrumentTool() const;

    QComboBox* pivot_target_ = nullptr;  // 0: mounted drill (tip), 1: short ball drill, 2: long ball drill
    QPushButton* pivot_start_ = nullptr;
    QPushButton* pivot_stop_ = nullptr;
    QProgressBar* pivot_progress_ = nullptr;
    QLabel* pivot_label_ = nullptr;
    QDoubleSpinBox* short_length_ = nullptr;
    QDoubleSpinBox* long_length_ = nullptr;
    QDoubleSpinBox* mounted_length_ = nullptr;  // 0: the long drill's tip
    QLabel* axis_drill_ = nullptr;
    QPushButton* axis_drill_button_ = nullptr;
    QLabel* calibration_ = nullptr;
    bool pivot_recording_ = false;
};

}  // namespace trident::gui
