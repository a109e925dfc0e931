#include "steps/register_step.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <cmath>
#include <spdlog/spdlog.h>

#include "steps/step_widgets.hpp"

namespace trident::gui {

namespace {

// A point collected from a recording: 15 frames with both tools seen, or 90 frames at most.
bool collected(const Recording& rec) { return rec.instrument_in_reference.size() >= 15 || rec.frames >= 90; }

}  // namespace

RegisterStep::RegisterStep(StepContext& context, QWidget* parent)
    : StepWidget(navigation::Step::REGISTER, context, parent),
      live_touches_(context.tracking().instrumentTool(), context.tracking().referenceTool()) {
    auto* v = new QVBoxLayout(this);
    auto* info = new QLabel("Touch the selected point with the tip and collect; redo one by collecting it again.", this);
    info->setWordWrap(true);
    v->addWidget(info);
    auto* method_row = new QHBoxLayout;
    method_row->addWidget(new QLabel("Method (site):", this));
    method_ = new QComboBox(this);
    method_->setObjectName("registrationMethod");
    method_row->addWidget(method_, 1);
    trace_button_ = button("Start tracing", "traceButton", this);
    trace_button_->setToolTip("Trace methods: run the tip over the occlusal and buccal surfaces of at least three teeth");
    method_row->addWidget(trace_button_);
    v->addLayout(method_row);
    connect(method_, &QComboBox::currentTextChanged, this, [this](const QString& name) {
        auto& model = context_.caseModel();
        if (name.isEmpty() || name.toStdString() == model.registrationMethod()) return;
        try {
            model.setRegistrationMethod(name.toStdString());
            spdlog::info("registration method: {} (input {})", name.toStdString(), model.registrationInputKind());
            showMethodKind();
            context_.caseChanged(CaseChange::REGISTRATION);
        } catch (const std::exception& e) {
            context_.say(e.what(), true);
        }
    });
    fiducials_ = new QTableWidget(0, 3, this);
    fiducials_->setObjectName("fiducialTable");
    fiducials_->setHorizontalHeaderLabels({"Image position (mm)", "Collected", "FRE (mm)"});
    fiducials_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
    fiducials_->horizontalHeader()->setStretchLastSection(true);
    fiducials_->setSelectionBehavior(QAbstractItemView::SelectRows);
    fiducials_->setSelectionMode(QAbstractItemView::SingleSelection);
    fiducials_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    fiducials_->setMinimumHeight(110);  // the header and three rows
    v->addWidget(fiducials_, 1);
    auto* row = new QHBoxLayout;
    auto* collect_button = button("Collect selected", "collectButton", this);
    auto* forget_button = button("Forget selected", "forgetButton", this);
    row->addWidget(collect_button);
    row->addWidget(forget_button);
    v->addLayout(row);
    auto_collect_ = new QCheckBox("Collect the selected fiducial when the tip rests on it", this);
    auto_collect_->setObjectName("autoCollect");
    v->addWidget(auto_collect_);
    auto* status_row = new QHBoxLayout;
    touch_ = new QLabel(this);
    touch_->setObjectName("touchLabel");
    status_row->addWidget(touch_, 1);
    trace_ = new QLabel(this);
    trace_->setObjectName("traceLabel");
    status_row->addWidget(trace_);
    v->addLayout(status_row);
    const auto arm = [this] { touch_armed_after_s_ = live_touches_.lastSampleS(); };
    connect(auto_collect_, &QCheckBox::toggled, this, arm);
    connect(fiducials_, &QTableWidget::itemSelectionChanged, this, arm);
    registration_ = new QLabel(this);
    registration_->setObjectName("registrationLabel");
    registration_->setWordWrap(true);
    v->addWidget(registration_);
    auto* check = new QGroupBox("Landmark (image mm)", this);
    auto* cv = new QVBoxLayout(check);
    auto* coordinates = new QHBoxLayout;
    const char* names[] = {"landmarkX", "landmarkY", "landmarkZ"};
    for (std::size_t i = 0; i < 3; ++i) {
        landmark_[i] = coordinate(names[i], check);
        coordinates->addWidget(landmark_[i]);
    }
    cv->addLayout(coordinates);
    auto* actions = new QHBoxLayout;
    auto* add_landmark = button("Add to the table", "addLandmarkButton", check);
    actions->addWidget(add_landmark);
    auto* touch_landmark = button("Touch to verify", "verifyLandmarkButton", check);
    actions->addWidget(touch_landmark);
    cv->addLayout(actions);
    v->addWidget(check);
    verification_ = new QLabel(this);
    verification_->setObjectName("verificationLabel");
    verification_->setWordWrap(true);
    v->addWidget(verification_);
    auto* accept = button("Accept registration", "acceptRegistrationButton", this);
    v->addWidget(accept);
    connect(touch_landmark, &QPushButton::clicked, this, [this] { touchLandmark(); });
    connect(add_landmark, &QPushButton::clicked, this, [this] { addLandmark(); });
    connect(trace_button_, &QPushButton::clicked, this, [this] { toggleTrace(); });
    connect(collect_button, &QPushButton::clicked, this, [this] { collect(); });
    connect(forget_button, &QPushButton::clicked, this, [this] { forget(); });
    connect(accept, &QPushButton::clicked, this,
            [this] { complete([this] { context_.caseModel().completeRegistration(); }); });
}

void RegisterStep::listMethods() {
    for (const auto& m : context_.caseModel().registrationMethods()) method_->addItem(QString::fromStdString(m));
    showCaseMethod();
}

void RegisterStep::showCaseMethod() {
    method_->setCurrentText(QString::fromStdString(context_.caseModel().registrationMethod()));
    showMethodKind();
}

void RegisterStep::showMethodKind() {
    bool trace = false;
    try {
        trace = context_.caseModel().registrationInputKind() == "trace";
    } catch (const std::exception& e) {
        context_.say(e.what(), true);
    }
    trace_button_->setEnabled(trace || tracing_);
    if (!trace && !tracing_) trace_->setText("");
}

void RegisterStep::addLandmark() {
    try {
        const auto k = context_.caseModel().addLandmark(landmarkMm());
        listPoints();
        fiducials_->selectRow(static_cast<int>(k));
        context_.caseChanged(CaseChange::REGISTRATION);
        context_.say(QString("Landmark L%1 added: touch it and collect").arg(context_.caseModel().registration().landmarks));
    } catch (const std::exception& e) {
        context_.say(QString("Landmark not added: %1").arg(e.what()), true);
    }
}

void RegisterStep::toggleTrace() {
    auto& tracking = context_.tracking();
    auto& model = context_.caseModel();
    if (!tracing_) {
        if (!model.instrument()) {
            context_.say("Calibrate the instrument first", true);
            return;
        }
        if (collecting_ || verifying_) {
            context_.say("Finish the collection in progress first", true);
            return;
        }
        tracking.startRecording();
        tracing_ = true;
        trace_button_->setText("Stop tracing");
        context_.say("Tracing: run the tip over the occlusal and buccal surfaces of at least three teeth…");
        return;
    }
    tracing_ = false;
    trace_button_->setText("Start tracing");
    const auto poses = tracking.stopRecording().instrument_in_reference;
    try {
        model.setTrace(model.traceTips(poses));
        context_.caseChanged(CaseChange::REGISTRATION);
        context_.say(QString("Trace taken: %1 points from %2 frames")
                         .arg(model.registration().trace_mm.size())
                         .arg(poses.size()));
    } catch (const std::exception& e) {
        context_.say(QString("Trace not taken: %1").arg(e.what()), true);
    }
    showMethodKind();
}

int RegisterStep::selectedFiducial() const { return fiducials_->currentRow(); }

Eigen::Vector3d RegisterStep::landmarkMm() const {
    Eigen::Vector3d at;
    for (std::size_t i = 0; i < 3; ++i) at(static_cast<int>(i)) = landmark_[i]->value();
    return at;
}

void RegisterStep::touchLandmark() {
    if (!context_.caseModel().registration().result) {
        context_.say("Register first: there is no registration to verify", true);
        return;
    }
    const Eigen::Vector3d at = landmarkMm();
    context_.tracking().startRecording();
    collecting_.reset();
    verifying_ = at;
    context_.say("Touch the landmark and hold still…");
}

void RegisterStep::collect() {
    const int r = fiducials_->currentRow();
    if (r < 0) {
        context_.say("Select a fiducial first", true);
        return;
    }
    if (tracing_) {
        context_.say("Stop tracing first", true);
        return;
    }
    if (!context_.caseModel().instrument()) {
        context_.say("Calibrate the instrument first", true);
        return;
    }
    context_.tracking().startRecording();
    collecting_ = static_cast<std::size_t>(r);
    context_.say(QString("Collecting fiducial %1…").arg(r + 1));
}

void RegisterStep::forget() {
    const int r = fiducials_->currentRow();
    if (r < 0) return;
    context_.caseModel().forgetFiducial(static_cast<std::size_t>(r));
    context_.caseChanged(CaseChange::REGISTRATION);
}

void RegisterStep::caseChanged(CaseChange what) {
    if (what == CaseChange::IMAGE) listPoints();
    if (what == CaseChange::REGISTRATION) {
        if (fiducials_->rowCount() != static_cast<int>(context_.caseModel().registration().points_mm.size())) listPoints();
        showRegistration();
    }
}

void RegisterStep::listPoints() {
    const auto& reg = context_.caseModel().registration();
    const std::size_t fiducials = reg.points_mm.size() - reg.landmarks;
    fiducials_->setRowCount(static_cast<int>(reg.points_mm.size()));
    for (std::size_t k = 0; k < reg.points_mm.size(); ++k) {
        const int i = static_cast<int>(k);
        const QString name = k < fiducials ? QString("F%1").arg(k + 1) : QString("L%1").arg(k - fiducials + 1);
        fiducials_->setVerticalHeaderItem(i, new QTableWidgetItem(name));
        fiducials_->setItem(i, 0, new QTableWidgetItem(fmt(reg.points_mm[k])));
    }
}

void RegisterStep::showRegistration() {
    const auto& model = context_.caseModel();
    const auto& reg = model.registration();
    auto& T = *fiducials_;
    for (int i = 0; i < T.rowCount(); ++i) {
        const auto k = static_cast<std::size_t>(i);
        const bool touched = k < reg.touched_mm.size() && reg.touched_mm[k];
        T.setItem(i, 1, new QTableWidgetItem(touched ? "yes" : "—"));
        const double fre = k < reg.fre_mm.size() ? reg.fre_mm[k] : NAN;
        T.setItem(i, 2, new QTableWidgetItem(std::isnan(fre) ? "—" : fmt(fre, 3)));
    }
    for (std::size_t k : reg.retouch) {
        if (static_cast<int>(k) < T.rowCount()) T.setItem(static_cast<int>(k), 1, new QTableWidgetItem("re-touch"));
    }
    if (!reg.retouch.empty() && !collecting_) T.selectRow(static_cast<int>(reg.retouch.front()));
    verification_->setText(reg.checks.empty() ? "" : verification_->text());
    if (reg.checks.empty()) verification_->setStyleSheet("");
    bool trace = false;
    try {
        trace = model.registrationInputKind() == "trace";
    } catch (const std::exception&) {
        // a method that cannot be configured: its refusal names the reason
    }
    if (!tracing_ && !trace) trace_->setText("");
    if (!tracing_ && trace) {
        trace_->setText(reg.trace_mm.empty() ? "No trace"
                                             : QString("Trace: %1 point%2")
                                                   .arg(reg.trace_mm.size())
                                                   .arg(reg.trace_mm.size() == 1 ? "" : "s"));
    }
    if (reg.result && reg.result->surface_rms_mm) {
        QString text = QString("Surface RMS %1 mm over %2 trace points, %3 rejected (limit %4 mm); predicted error at "
                               "the apex %5 mm")
                           .arg(fmt(*reg.result->surface_rms_mm, 3))
                           .arg(reg.result->points_used)
                           .arg(reg.result->points_rejected)
                           .arg(fmt(model.registrationLimits().max_fre_mm, 2))
                           .arg(fmt(reg.predicted_tre_mm, 3));
        for (const auto& w : reg.result->warnings) text += "\nwarning: " + QString::fromStdString(w);
        registration_->setText(text);
        registration_->setStyleSheet("");
    } else if (reg.result) {
        QString text = QString("FRE RMS %1 mm over %2 of %3 fiducials (limit %4 mm); predicted TRE at the apex %5 mm")
                           .arg(fmt(reg.result->fre_rms_mm, 3))
                           .arg(reg.result->points_used)
                           .arg(reg.result->fre_mm.size())
                           .arg(fmt(model.registrationLimits().max_fre_mm, 2))
                           .arg(fmt(reg.predicted_tre_mm, 3));
        for (const auto& w : reg.result->warnings) text += "\nwarning: " + QString::fromStdString(w);
        registration_->setText(text);
        registration_->setStyleSheet("");
    } else if (!reg.refusal.empty()) {
        registration_->setText("Registration refused: " + QString::fromStdString(reg.refusal));
        registration_->setStyleSheet(kAlarmStyle);
    } else {
        registration_->setText(trace ? "Collect at least 3 points (the coarse start) and trace the teeth"
                                     : "Collect at least 3 fiducials");
        registration_->setStyleSheet("");
    }
}

void RegisterStep::refresh(const TrackingSnapshot& snap, bool in_front) {
    if (tracing_) trace_->setText(QString("Tracing: %1 frames").arg(context_.tracking().recording().instrument_in_reference.size()));
    if (collecting_) finishCollecting();
    if (in_front && context_.caseModel().instrument()) updateLiveTouch(snap);
    if (verifying_) finishVerifying();
}

void RegisterStep::finishCollecting() {
    auto& tracking = context_.tracking();
    if (!collected(tracking.recording())) return;
    const std::size_t k = *collecting_;
    collecting_.reset();
    const auto done = tracking.stopRecording();
    try {
        context_.caseModel().touchFiducial(k, done.instrument_in_reference);
        context_.caseChanged(CaseChange::REGISTRATION);
        context_.say(QString("Fiducial %1 collected (%2 frames)").arg(k + 1).arg(done.instrument_in_reference.size()));
        if (static_cast<int>(k) + 1 < fiducials_->rowCount()) fiducials_->selectRow(static_cast<int>(k) + 1);
    } catch (const std::exception& e) {
        context_.say(QString("Fiducial %1 not collected: %2").arg(k + 1).arg(e.what()), true);
    }
}

void RegisterStep::finishVerifying() {
    auto& tracking = context_.tracking();
    if (!collected(tracking.recording())) return;
    const Eigen::Vector3d at = *verifying_;
    verifying_.reset();
    try {
        const auto& c = context_.caseModel().verifyLandmark(at, tracking.stopRecording().instrument_in_reference);
        const QString text = QString("Landmark (%1, %2, %3): %4 mm from where the registration puts it (limit %5 mm)")
                                 .arg(fmt(at.x(), 1), fmt(at.y(), 1), fmt(at.z(), 1), fmt(c.distance_mm, 2),
                                      fmt(c.limit_mm, 2));
        spdlog::log(c.alarm ? spdlog::level::err : spdlog::level::info, "registration verification: {}", text.toStdString());
        verification_->setText(c.alarm ? "ALARM — " + text + ": do not navigate; re-touch the fiducials" : text);
        verification_->setStyleSheet(c.alarm ? kAlarmStyle : "");
        context_.say(c.alarm ? "Registration verification failed: " + text : "Registration verified: " + text, c.alarm);
    } catch (const std::exception& e) {
        context_.say(QString("Landmark not verified: %1").arg(e.what()), true);
    }
}

void RegisterStep::updateLiveTouch(const TrackingSnapshot& snap) {
    auto& model = context_.caseModel();
    std::optional<igt::TouchUpdate> taken;
    try {
        taken = live_touches_.update(snap, model.instrument()->tip_mm);
    } catch (const std::exception& e) {  // a pose in another frame, a clock going back
        touch_->setText(QString("Touch detection: %1").arg(e.what()));
        live_touches_.reset();
        return;
    }
    if (const auto now = live_touches_.current()) {
        touch_->setText(QString("Tip at rest: %1 s, RMS %2 mm (tolerance %3 mm)")
                            .arg(fmt(now->end_s - now->begin_s, 1), fmt(now->rms_mm, 2),
                                 fmt(live_touches_.toleranceMm(), 2)));
    } else if (!taken) {
        touch_->setText(QString("Tip moving (a touch: at rest within %1 mm for 0.5 s)")
                            .arg(fmt(live_touches_.toleranceMm(), 2)));
    }
    if (!taken) return;
    const auto& t = taken->taken;
    touch_->setText(QString("Touch taken: %1 frames, RMS %2 mm").arg(t.frames).arg(fmt(t.rms_mm, 2)));
    const int row = fiducials_->currentRow();
    // Only a touch begun after the fiducial was selected (or collecting on touch was switched on) is its touch.
    if (!auto_collect_->isChecked() || tracing_ || collecting_ || verifying_ || row < 0 ||
        t.begin_s < touch_armed_after_s_) {
        return;
    }
    try {
        model.setTouchedPoint(static_cast<std::size_t>(row), t.point);
        context_.caseChanged(CaseChange::REGISTRATION);
        context_.say(QString("Fiducial %1 collected from a touch (%2 frames)").arg(row + 1).arg(t.frames));
        if (row + 1 < fiducials_->rowCount()) fiducials_->selectRow(row + 1);
    } catch (const std::exception& e) {
        context_.say(QString("Fiducial %1 not collected: %2").arg(row + 1).arg(e.what()), true);
    }
}

}  // namespace trident::gui
