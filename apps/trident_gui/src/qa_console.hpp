#pragma once
// The QA console (QA sites only): buttons that make the simulated operator's hand do the procedure (pivot,
// touch the selected fiducial or the landmark, trace the teeth, hover, drill with a chosen error, wander), block cameras and
// unplug the tracker. It reads the targets from the steps' pages; the steps know nothing of it.
#include <QGroupBox>

#include "trident/gui/qa_driver.hpp"

class QDoubleSpinBox;

namespace trident::gui {

class StepContext;
class CalibrateInstrumentStep;
class RegisterStep;

class QaConsole : public QGroupBox {
public:
    // `qa` null: not a QA site (the console is hidden).
    QaConsole(QaDriver* qa, StepContext& context, const CalibrateInstrumentStep& calibrate,
              const RegisterStep& registration, QWidget* parent = nullptr);

private:
    void touchFiducial();
    void drill();
    void traceTeeth();

    QaDriver* qa_;
    StepContext& context_;
    const CalibrateInstrumentStep& calibrate_;
    const RegisterStep& register_;
    QDoubleSpinBox* lateral_ = nullptr;
    QDoubleSpinBox* angle_ = nullptr;
};

}  // namespace trident::gui
