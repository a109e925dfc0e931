#include "steps/calibrate_instrument_step.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QVBoxLayout>
#include <cmath>

#include "steps/step_widgets.hpp"

namespace trident::gui {

CalibrateInstrumentStep::CalibrateInstrumentStep(StepContext& context, QWidget* parent)
    : StepWidget(navigation::Step::CALIBRATE_INSTRUMENT, context, parent) {
    auto* page = new QWidget;
    auto* v = new QVBoxLayout(page);
    auto* info = new QLabel("Put the drill's ball tip in the calibration pit, record, and rotate the handpiece "
                            "about it (cone of about ±20°, all round).", page);
    info->setWordWrap(true);
    v->addWidget(info);
    auto* target_row = new QHBoxLayout;
    target_row->addWidget(new QLabel("Drill in the chuck:", page));
    pivot_target_ = new QComboBox(page);
    pivot_target_->setObjectName("pivotTarget");
    pivot_target_->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
    pivot_target_->setMinimumContentsLength(16);
    pivot_target_->addItems({"mounted drill: tip (axis from the tool file)", "short ball drill (l1): axis",
                             "long ball drill (l2): axis"});
    target_row->addWidget(pivot_target_, 1);
    v->addLayout(target_row);
    pivot_start_ = button("Start pivot recording", "pivotStartButton", page);
    pivot_stop_ = button("Stop and calibrate", "pivotStopButton", page);
    pivot_stop_->setEnabled(false);
    v->addWidget(pivot_start_);
    pivot_progress_ = new QProgressBar(page);
    pivot_progress_->setObjectName("pivotProgress");
    pivot_progress_->setRange(0, 100);
    v->addWidget(pivot_progress_);
    pivot_label_ = new QLabel(page);
    pivot_label_->setObjectName("pivotLabel");
    pivot_label_->setWordWrap(true);
    v->addWidget(pivot_label_);
    v->addWidget(pivot_stop_);
    // Axis and drill (paper eqs. 14-23): pivots of a short and a long ball drill of known lengths.
    auto* ad = new QGroupBox("Axis and drill: two ball drills (eqs. 14-23)", page);
    auto* adl = new QVBoxLayout(ad);
    const auto length = [&](const char* name, double value) {
        auto* sb = new QDoubleSpinBox(ad);
        sb->setObjectName(name);
        sb->setRange(0, 80);
        sb->setDecimals(1);
        sb->setSuffix(" mm");
        sb->setValue(value);
        return sb;
    };
    short_length_ = length("shortLength", 20.0);
    long_length_ = length("longLength", 32.0);
    mounted_length_ = length("mountedLength", 0.0);
    mounted_length_->setSpecialValueText("= long drill");
    auto* lengths = new QGridLayout;
    lengths->addWidget(new QLabel("short l1", ad), 0, 0);
    lengths->addWidget(short_length_, 0, 1);
    lengths->addWidget(new QLabel("long l2", ad), 0, 2);
    lengths->addWidget(long_length_, 0, 3);
    lengths->addWidget(new QLabel("surgery drill l3", ad), 1, 0, 1, 2);
    lengths->addWidget(mounted_length_, 1, 3);
    adl->addLayout(lengths);
    axis_drill_ = new QLabel("short drill: not recorded\nlong drill: not recorded", ad);
    axis_drill_->setObjectName("axisDrillLabel");
    axis_drill_->setWordWrap(true);
    adl->addWidget(axis_drill_);
    axis_drill_button_ = button("Calibrate axis and drill", "axisDrillButton", ad);
    axis_drill_button_->setEnabled(false);
    adl->addWidget(axis_drill_button_);
    adl->setContentsMargins(6, 4, 6, 4);
    adl->setSpacing(3);
    v->addWidget(ad);
    calibration_ = new QLabel(page);
    calibration_->setObjectName("calibrationResult");
    calibration_->setWordWrap(true);
    v->addWidget(calibration_);
    auto* load = button("Load instrument file…", "loadInstrumentButton", page);
    auto* accept = button("Accept calibration", "acceptCalibrationButton", page);
    auto* buttons = new QHBoxLayout;
    buttons->addWidget(load);
    buttons->addWidget(accept);
    v->addStretch(1);
    v->addLayout(buttons);
    // The page is the tallest: it scrolls rather than squeezing its rows on small screens.
    auto* scroll = new QScrollArea(this);
    scroll->setWidget(page);
    scroll->setWidgetResizable(true);
    scroll->setFrameShape(QFrame::NoFrame);
    scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    auto* outer = new QVBoxLayout(this);
    outer->setContentsMargins(0, 0, 0, 0);
    outer->addWidget(scroll);
    connect(pivot_start_, &QPushButton::clicked, this, [this] { startPivot(); });
    connect(pivot_stop_, &QPushButton::clicked, this, [this] { stopPivot(); });
    connect(axis_drill_button_, &QPushButton::clicked, this, [this] { calibrateAxisAndDrill(); });
    connect(load, &QPushButton::clicked, this, [this] { loadInstrumentFile(); });
    connect(accept, &QPushButton::clicked, this, [this] {
        complete([this] {
            auto& model = context_.caseModel();
            model.completeCalibration();
            const auto file = QString::fromStdString(model.instrumentFile().string());
            context_.say(QString("Instrument saved to %1").arg(file));
        });
    });
}

double CalibrateInstrumentStep::shortLengthMm() const { return short_length_->value(); }
double CalibrateInstrumentStep::longLengthMm() const { return long_length_->value(); }
double CalibrateInstrumentStep::mountedLengthMm() const {
    return mounted_length_->value() > 0 ? mounted_length_->value() : long_length_->value();
}

const ToolDefinition* CalibrateInstrumentStep::instrumentTool() const {
    const auto& tracking = context_.tracking();
    for (const auto& t : tracking.site().tools) {
        if (t.name == tracking.instrumentTool()) return &t;
    }
    return nullptr;
}

void CalibrateInstrumentStep::startPivot() {
    context_.tracking().startRecording();
    pivot_recording_ = true;
    pivot_start_->setEnabled(false);
    pivot_stop_->setEnabled(true);
    context_.say("Recording the pivot…");
}

void CalibrateInstrumentStep::stopPivot() {
    pivot_recording_ = false;
    pivot_start_->setEnabled(true);
    pivot_stop_->setEnabled(false);
    const auto rec = context_.tracking().stopRecording();
    const ToolDefinition* tool = instrumentTool();
    if (!tool) {
        context_.say("The site has no instrument tool", true);
        return;
    }
    auto& model = context_.caseModel();
    const int target = pivot_target_->currentIndex();
    try {
        if (target == 0) {
            model.calibratePivot(rec.instrument_poses, *tool);
            context_.caseChanged(CaseChange::INSTRUMENT);
            context_.say("Pivot calibrated");
        } else {
            const auto which = target == 1 ? BallDrill::SHORT : BallDrill::LONG;
            const auto& r = model.setBallDrillPivot(which, rec.instrument_poses);
            context_.say(QString("%1 ball drill calibrated: pivot RMS %2 mm")
                             .arg(target == 1 ? "Short" : "Long", fmt(r.rms_mm, 3)));
            // Next: the long drill after the short one.
            if (target == 1 && !model.ballDrillPivot(BallDrill::LONG)) pivot_target_->setCurrentIndex(2);
        }
    } catch (const std::exception& e) {
        context_.say(QString("Pivot calibration refused: %1").arg(e.what()), true);
    }
    const auto line = [&](BallDrill b, const char* name) {
        const auto& p = model.ballDrillPivot(b);
        return p ? QString("%1: %2 mm, RMS %3").arg(name, fmt(p->tip_offset_mm), fmt(p->rms_mm, 3))
                 : QString("%1: not recorded").arg(name);
    };
    axis_drill_->setText(line(BallDrill::SHORT, "short") + "\n" + line(BallDrill::LONG, "long"));
    axis_drill_button_->setEnabled(model.ballDrillPivot(BallDrill::SHORT) && model.ballDrillPivot(BallDrill::LONG));
}

void CalibrateInstrumentStep::calibrateAxisAndDrill() {
    const ToolDefinition* tool = instrumentTool();
    if (!tool) return context_.say("The site has no instrument tool", true);
    AxisDrillSettings settings;
    settings.short_length_mm = short_length_->value();
    settings.long_length_mm = long_length_->value();
    if (mounted_length_->value() > 0) settings.mounted_length_mm = mounted_length_->value();
    try {
        const auto& r = context_.caseModel().calibrateAxisAndDrill(settings, *tool);
        context_.caseChanged(CaseChange::INSTRUMENT);
        context_.say(QString("Axis and drill calibrated: tip distance %1 mm (length mismatch %2 mm), drill fit %3 mm")
                         .arg(fmt(r.axis.tip_distance_mm), fmt(r.axis.length_mismatch_mm, 3), fmt(r.drill.fre_mm, 3)));
    } catch (const std::exception& e) {
        context_.say(QString("Axis and drill calibration refused: %1").arg(e.what()), true);
    }
}

void CalibrateInstrumentStep::loadInstrumentFile() {
    const QString f = QFileDialog::getOpenFileName(window(), "Instrument file", {}, "JSON (*.json)");
    if (f.isEmpty()) return;
    try {
        context_.caseModel().loadInstrument(f.toStdString());
        context_.caseChanged(CaseChange::INSTRUMENT);
    } catch (const std::exception& e) {
        context_.say(e.what(), true);
    }
}

void CalibrateInstrumentStep::caseChanged(CaseChange what) {
    const auto& model = context_.caseModel();
    const auto& ins = model.instrument();
    if (what != CaseChange::INSTRUMENT || !ins) return;
    QString text = QString("Instrument '%1' on '%2'\nTip %3 mm\nAxis %4")
                       .arg(QString::fromStdString(ins->name), QString::fromStdString(ins->tool), fmt(ins->tip_mm),
                            QString("(%1, %2, %3)").arg(fmt(ins->axis.x(), 3), fmt(ins->axis.y(), 3), fmt(ins->axis.z(), 3)));
    if (const auto& p = model.pivot()) {
        text += QString("\nPivot RMS %1 mm, %2 samples (%3 rejected), spread %4°")
                    .arg(fmt(p->rms_mm, 3))
                    .arg(p->samples_used)
                    .arg(p->samples_rejected)
                    .arg(fmt(p->rotation_spread.max_deg, 1));
        for (const auto& w : p->warnings) text += "\nwarning: " + QString::fromStdString(w);
    }
    if (const auto& ad = model.axisDrill()) {
        text += QString("\nBall drills %1 / %2 mm: tips %3 mm apart (mismatch %4)")
                    .arg(fmt(ad->settings.short_length_mm, 1), fmt(ad->settings.long_length_mm, 1),
                         fmt(ad->axis.tip_distance_mm), fmt(ad->axis.length_mismatch_mm, 3));
        text += QString("\nDrill model fit %1 mm (eqs. 21-23)").arg(fmt(ad->drill.fre_mm, 3));
        for (const auto& w : ad->axis.warnings) text += "\nwarning: " + QString::fromStdString(w);
    }
    calibration_->setText(text);
}

void CalibrateInstrumentStep::refresh(const TrackingSnapshot&, bool) {
    if (!pivot_recording_) return;
    const auto p = CaseModel::pivotProgress(context_.tracking().recording().instrument_poses);
    pivot_progress_->setValue(static_cast<int>(std::lround(100.0 * p.fraction)));
    pivot_label_->setText(QString("%1 / %2 poses, rotation %3° / %4° (second axis %5°)%6")
                              .arg(p.samples)
                              .arg(p.samples_needed)
                              .arg(fmt(p.spread_deg, 1))
                              .arg(fmt(p.spread_needed_deg, 0))
                              .arg(fmt(p.second_axis_deg, 1))
                              .arg(p.ready ? "  — ready, stop to calibrate" : ""));
}

}  // namespace trident::gui
