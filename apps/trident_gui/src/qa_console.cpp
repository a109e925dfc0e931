#include "qa_console.hpp"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QLabel>
#include <QPushButton>

#include "trident/phantom/trace.hpp"

#include "steps/calibrate_instrument_step.hpp"
#include "steps/register_step.hpp"
#include "steps/step_widgets.hpp"

namespace trident::gui {

QaConsole::QaConsole(QaDriver* qa, StepContext& context, const CalibrateInstrumentStep& calibrate,
                     const RegisterStep& registration, QWidget* parent)
    : QGroupBox("QA console: simulated operator", parent),
      qa_(qa),
      context_(context),
      calibrate_(calibrate),
      register_(registration) {
    setObjectName("qaConsole");
    auto* g = new QGridLayout(this);
    auto* rest = button("Rest", "qaRest", this);
    auto* pivot = button("Pivot in pit", "qaPivot", this);
    auto* pivot_short = button("Pivot short drill", "qaPivotShort", this);
    auto* pivot_long = button("Pivot long drill", "qaPivotLong", this);
    auto* touch = button("Touch fiducial", "qaTouch", this);
    auto* touch_landmark = button("Touch landmark", "qaTouchLandmark", this);
    auto* trace = button("Trace teeth", "qaTrace", this);
    trace->setToolTip("The simulated hand steps the tip over the occlusal and buccal surfaces of 47, 45, 44, 43");
    auto* hover = button("Hover over entry", "qaHover", this);
    auto* drill_button = button("Drill along plan", "qaDrill", this);
    auto* wander = button("Wander", "qaWander", this);
    lateral_ = coordinate("qaLateral", this);
    lateral_->setRange(-5, 5);
    lateral_->setSuffix(" mm");
    angle_ = coordinate("qaAngle", this);
    angle_->setRange(-20, 20);
    angle_->setSuffix("°");
    g->addWidget(rest, 0, 0);
    g->addWidget(pivot, 0, 1);
    g->addWidget(touch, 0, 2);
    g->addWidget(hover, 1, 0);
    g->addWidget(wander, 1, 1);
    g->addWidget(drill_button, 1, 2);
    g->addWidget(touch_landmark, 5, 0);
    g->addWidget(trace, 5, 1);
    g->addWidget(new QLabel("drill error: lateral", this), 2, 0);
    g->addWidget(lateral_, 2, 1);
    g->addWidget(angle_, 2, 2);
    g->addWidget(pivot_short, 4, 0);
    g->addWidget(pivot_long, 4, 1);
    auto* unplug = new QCheckBox("unplug tracker", this);
    unplug->setObjectName("qaDisconnect");
    g->addWidget(unplug, 4, 2);
    connect(unplug, &QCheckBox::toggled, this, [this](bool on) {
        if (qa_) qa_->disconnectTracker(on);
    });
    // The QA hand puts a ball drill of length l in the chuck: its tip is (l - l3) along the true axis
    // from the true tip of the mounted drill (length l3: the surgery drill, or the long one).
    connect(pivot_short, &QPushButton::clicked, this,
            [this] { qa_->pivot(25.0, 3.0, calibrate_.shortLengthMm() - calibrate_.mountedLengthMm()); });
    connect(pivot_long, &QPushButton::clicked, this,
            [this] { qa_->pivot(25.0, 3.0, calibrate_.longLengthMm() - calibrate_.mountedLengthMm()); });
    int col = 0;
    for (const char* cam : {"left", "middle", "right"}) {
        auto* cb = new QCheckBox(QString("block %1").arg(cam), this);
        cb->setObjectName(QString("qaBlock_%1").arg(cam));
        g->addWidget(cb, 3, col++);
        connect(cb, &QCheckBox::toggled, this, [this, name = std::string(cam)](bool on) {
            if (qa_) qa_->blockCamera(name, on);
        });
    }
    connect(rest, &QPushButton::clicked, this, [this] { qa_->rest(); });
    connect(pivot, &QPushButton::clicked, this, [this] { qa_->pivot(); });
    connect(wander, &QPushButton::clicked, this, [this] { qa_->wander(); });
    connect(touch, &QPushButton::clicked, this, [this] { touchFiducial(); });
    // The simulated hand touches the verification landmark given in the register step.
    connect(touch_landmark, &QPushButton::clicked, this, [this] { qa_->touch(register_.landmarkMm(), 0.05, 99); });
    connect(trace, &QPushButton::clicked, this, [this] { traceTeeth(); });
    connect(hover, &QPushButton::clicked, this, [this] {
        const auto& plan = context_.caseModel().plan();
        if (!plan) return context_.say("QA: no plan", true);
        qa_->hover(plan->entry_mm, plan->apex_mm);
    });
    connect(drill_button, &QPushButton::clicked, this, [this] { drill(); });
    setVisible(qa_ != nullptr);
}

void QaConsole::touchFiducial() {
    const int r = register_.selectedFiducial();
    const auto& image = context_.caseModel().image();
    if (!image || r < 0 || r >= static_cast<int>(image->fiducials_mm.size())) {
        context_.say("QA: select a fiducial in the register step", true);
        return;
    }
    // The simulated hand touches the bead's true centre when the phantom's truth is known.
    const auto k = static_cast<std::size_t>(r);
    const auto target = image->truth && k < image->truth->fiducials_mm.size() ? image->truth->fiducials_mm[k]
                                                                              : image->fiducials_mm[k];
    qa_->touch(target, 0.05, static_cast<unsigned>(r + 1));
}

void QaConsole::traceTeeth() {
    const auto& image = context_.caseModel().image();
    if (!image || !image->truth) return context_.say("QA: tracing needs a phantom image with its truth", true);
    // Points on the true crowns (the phantom's analytic teeth), tooth by tooth; the tracker adds its noise.
    phantom::TraceSimulationOptions o;
    o.noise_mm = 0.0;
    o.points_per_tooth = 75;
    try {
        const auto points = phantom::simulateTrace(*image->truth, o).surface_image;
        const double seconds = qa_->trace(points, 0.02);  // 50 points a second: each seen by a 60 Hz tracker
        context_.say(QString("QA: tracing %1 points on teeth 47, 45, 44, 43 (%2 s)").arg(points.size()).arg(seconds, 0, 'f', 1));
    } catch (const std::exception& e) {
        context_.say(QString("QA: cannot trace: %1").arg(e.what()), true);
    }
}

void QaConsole::drill() {
    const auto& plan = context_.caseModel().plan();
    if (!plan) return context_.say("QA: no plan", true);
    const auto t = qa_->drill(plan->entry_mm, plan->apex_mm, lateral_->value(), angle_->value());
    context_.say(QString("QA: drilling from %1 to %2 (truth)").arg(fmt(t.entry_mm), fmt(t.apex_mm)));
}

}  // namespace trident::gui
