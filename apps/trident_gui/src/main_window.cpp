#include "main_window.hpp"

#include <QApplication>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QGridLayout>
#include <QLabel>
#include <QListWidget>
#include <QSplitter>
#include <QStackedWidget>
#include <QTimer>
#include <QToolBar>
#include <QVBoxLayout>
#include <cmath>
#include <cstdio>

#include "qa_console.hpp"
#include "steps/calibrate_instrument_step.hpp"
#include "steps/load_image_step.hpp"
#include "steps/navigate_step.hpp"
#include "steps/plan_step.hpp"
#include "steps/register_step.hpp"
#include "steps/step_widgets.hpp"
#include "steps/verify_step.hpp"
#include "trident/phantom/phantom.hpp"

namespace trident::gui {

using navigation::Step;

namespace {

QString stepTitle(Step s) {
    switch (s) {
        case Step::LOAD_IMAGE: return "1. Load CBCT";
        case Step::PLAN: return "2. Plan implant";
        case Step::CALIBRATE_INSTRUMENT: return "3. Calibrate instrument";
        case Step::REGISTER: return "4. Register patient";
        case Step::NAVIGATE: return "5. Navigate";
        case Step::VERIFY: return "6. Verify";
    }
    return "?";
}

}  // namespace

// What the steps see of the window.
class MainWindow::Wiring final : public StepContext {
public:
    explicit Wiring(MainWindow& window) : w_(window) {}
    CaseModel& caseModel() override { return *w_.case_; }
    TrackingService& tracking() override { return *w_.tracking_; }
    const SharedViews& views() const override { return w_.views_; }
    void say(const QString& text, bool error) override { w_.say(text, error); }
    void caseChanged(CaseChange what) override { w_.caseChanged(what); }
    void stepDone(Step step) override { w_.stepDone(step); }

private:
    MainWindow& w_;
};

MainWindow::MainWindow(std::unique_ptr<TrackingService> tracking, const std::filesystem::path& case_dir, QWidget* parent)
    : QMainWindow(parent), tracking_(std::move(tracking)), wiring_(std::make_unique<Wiring>(*this)) {
    setWindowTitle(QString("Trident — %1").arg(QString::fromStdString(tracking_->site().name)));
    std::string why;
    qa_ = QaDriver::forSite(tracking_->site(), tracking_->instrumentTool(), tracking_->referenceTool(), &why);
    alarm_sound_ = std::make_unique<AlarmSound>(tracking_->site().gui);
    buildUi();
    try {
        const auto& roles = tracking_->session().roles();
        case_ = std::make_unique<CaseModel>(case_dir, &roles);
        case_->setRegistrationLimits(roles.registrationLimits());
        register_->listMethods();
        const auto problems = case_->restore();
        register_->showCaseMethod();
        for (const auto& p : problems) say(QString::fromStdString("could not restore " + p), true);
        if (case_->image()) caseChanged(CaseChange::IMAGE);
        if (case_->plan()) caseChanged(CaseChange::PLAN);
        if (case_->instrument()) caseChanged(CaseChange::INSTRUMENT);
        if (case_->registration().result) caseChanged(CaseChange::REGISTRATION);
        if (case_->verification()) caseChanged(CaseChange::VERIFICATION);
        if (problems.empty() && case_->workflow().next()) {
            say(QString("Case %1").arg(QString::fromStdString(case_dir.string())));
        }
    } catch (const std::exception& e) {
        say(QString("Cannot open the case folder: %1").arg(e.what()), true);
    }
    if (!tracking_->start()) say(QString::fromStdString("Tracker not started: " + tracking_->lastError()), true);
    was_running_ = tracking_->running();
    if (const auto e = alarm_sound_->error(); !e.empty()) {
        sound_error_said_ = e;
        say(QString::fromStdString("Alarm sound not available: " + e + " (alarms are shown, but silent)"), true);
    }
    if (qa_) qa_->rest();
    refreshSteps();
    if (case_ && case_->workflow().next()) showStep(*case_->workflow().next());
    views_.view3d->onPresented([this] { meter_.presented(); });
    auto* timer = new QTimer(this);
    timer->setTimerType(Qt::PreciseTimer);
    connect(timer, &QTimer::timeout, this, [this] { refresh(); });
    timer->start(15);
}

MainWindow::~MainWindow() {
    tracking_->stop();
    delete centralWidget();  // the pages and the views go before the case and the tracking they show
}

void MainWindow::say(const QString& text, bool error) {
    last_message_ = text;
    if (!message_) return;
    message_->setText(text);
    message_->setStyleSheet(error ? kAlarmStyle : "color: #c0e0ff; padding: 4px;");
}

void MainWindow::buildUi() {
    auto* toolbar = addToolBar("Tracker");
    toolbar->setObjectName("toolbar");
    auto* reconnect = toolbar->addAction("Reconnect tracker", this, [this] {
        if (tracking_->start()) {
            was_running_ = true;
            say("Tracker reconnected");
        } else {
            say(QString::fromStdString("Tracker not started: " + tracking_->lastError()), true);
        }
    });
    reconnect->setObjectName("reconnectAction");
    toolbar->addAction("Reset 3D view", this, [this] { views_.view3d->resetCamera(); });

    auto* split = new QSplitter(this);
    setCentralWidget(split);

    // Workflow panel: the message, the steps, the page of the current step, the QA console.
    auto* left = new QWidget(split);
    left->setObjectName("workflowPanel");
    auto* lv = new QVBoxLayout(left);
    message_ = new QLabel(left);
    message_->setObjectName("messageLabel");
    message_->setWordWrap(true);
    lv->addWidget(message_);
    step_list_ = new QListWidget(left);
    step_list_->setObjectName("stepList");
    step_list_->setMinimumHeight(126);
    step_list_->setMaximumHeight(130);
    for (Step s : navigation::kAllSteps) step_list_->addItem(stepTitle(s));
    lv->addWidget(step_list_);
    pages_stack_ = new QStackedWidget(left);
    lv->addWidget(pages_stack_, 1);
    connect(step_list_, &QListWidget::currentRowChanged, this, [this](int row) {
        if (row >= 0) showStep(navigation::kAllSteps[row]);
    });
    auto& context = *wiring_;
    auto* load_image = new LoadImageStep(context);
    auto* plan = new PlanStep(context);
    calibrate_ = new CalibrateInstrumentStep(context);
    register_ = new RegisterStep(context);
    navigate_ = new NavigateStep(context);
    steps_ = {load_image, plan, calibrate_, register_, navigate_, new VerifyStep(context)};
    for (auto* s : steps_) pages_stack_->addWidget(s);
    lv->addWidget(new QaConsole(qa(), context, *calibrate_, *register_, left));

    auto* views = buildViews(split);
    views_.status = new StatusPanel(split);
    split->addWidget(left);
    split->addWidget(views);
    split->addWidget(views_.status);
    split->setStretchFactor(0, 0);
    split->setStretchFactor(1, 1);
    split->setStretchFactor(2, 0);
    left->setMinimumWidth(360);
    left->setMaximumWidth(440);
    views_.status->setMaximumWidth(330);
}

QWidget* MainWindow::buildViews(QWidget* parent) {
    // 3D and target on top, three slices below, the panoramic at the bottom.
    auto* views = new QWidget(parent);
    auto* grid = new QGridLayout(views);
    grid->setContentsMargins(2, 2, 2, 2);
    views_.view3d = new View3D(views);
    views_.view3d->setObjectName("view3d");
    views_.target = new TargetView(views);
    grid->addWidget(views_.view3d, 0, 0, 1, 2);
    grid->addWidget(views_.target, 0, 2);
    const SliceOrientation o[] = {SliceOrientation::AXIAL, SliceOrientation::CORONAL, SliceOrientation::SAGITTAL};
    for (int i = 0; i < 3; ++i) {
        auto* slice = new SliceView(o[i], views);
        views_.slices[static_cast<std::size_t>(i)] = slice;
        slice->setObjectName(QString("slice_%1").arg(toString(o[i])).toLower());
        grid->addWidget(slice, 1, i);
        slice->onClick([this](const Eigen::Vector3d& p) {
            if (page(current_)->sliceClicked(p)) return;
            for (auto* s : views_.slices) s->setCenter(p);
        });
    }
    views_.panoramic = new PanoramicView(views);
    grid->addWidget(views_.panoramic, 2, 0, 1, 3);
    grid->setRowStretch(2, 1);
    grid->setRowStretch(0, 3);
    grid->setRowStretch(1, 2);
    grid->setColumnStretch(0, 1);
    grid->setColumnStretch(1, 1);
    grid->setColumnStretch(2, 1);
    return views;
}

void MainWindow::refreshSteps() {
    if (!case_) return;
    const auto& wf = case_->workflow();
    for (int i = 0; i < step_list_->count(); ++i) {
        const Step s = navigation::kAllSteps[i];
        auto* item = step_list_->item(i);
        const bool done = wf.done(s);
        const bool can = wf.missing(s).empty();
        item->setText(stepTitle(s) + (done ? "   ✔ done" : can ? "" : "   (locked)"));
        item->setForeground(done ? QColor(80, 190, 100) : can ? palette().text().color() : QColor(140, 140, 140));
    }
}

void MainWindow::showStep(Step step) {
    if (!case_) return;
    const auto missing = case_->workflow().missing(step);
    if (!missing.empty()) {
        QStringList names;
        for (Step m : missing) names << stepTitle(m);
        say(QString("%1 needs: %2").arg(stepTitle(step), names.join(", ")), true);
        step_list_->blockSignals(true);
        step_list_->setCurrentRow(static_cast<int>(current_));
        step_list_->blockSignals(false);
        return;
    }
    current_ = step;
    // The verify step looks at the drilled hole inside the bone and the plan.
    views_.view3d->setSeeThrough(step == Step::VERIFY);
    step_list_->blockSignals(true);
    step_list_->setCurrentRow(static_cast<int>(step));
    step_list_->blockSignals(false);
    pages_stack_->setCurrentIndex(static_cast<int>(step));
    page(step)->shown();
}

void MainWindow::stepDone(Step step) {
    refreshSteps();
    say(QString("%1: done, saved in the case").arg(stepTitle(step)));
    if (!screenshot_dir_.empty()) {
        char name[64];
        std::snprintf(name, sizeof name, "%02d_%s.png", ++screenshots_, navigation::toString(step));
        saveScreenshot(screenshot_dir_ / name);
    }
    const auto next = case_->workflow().next();
    if (next) showStep(*next);
}

void MainWindow::caseChanged(CaseChange what) {
    // The registration is shown on the image's fiducials: nothing to show without an image.
    if (what == CaseChange::REGISTRATION && !case_->image()) return;
    showInViews(what);
    for (auto* s : steps_) s->caseChanged(what);
    // A new image: the registration on its fiducials.
    if (what == CaseChange::IMAGE) caseChanged(CaseChange::REGISTRATION);
}

void MainWindow::showInViews(CaseChange what) {
    auto& V = views_;
    switch (what) {
        case CaseChange::IMAGE: {
            const auto& img = *case_->image();
            volume_ = makeVtkVolume(img.volume);
            V.view3d->setVolume(volume_);
            V.view3d->setFiducials(img.fiducials_mm, {});
            for (auto* s : V.slices) {
                s->setVolume(volume_);
                s->setFiducials(img.fiducials_mm);
            }
            if (const auto arch = fitArch(*img.volume)) {
                V.panoramic->setPanoramic(makePanoramic(*img.volume, *arch));
            } else {
                V.panoramic->setPanoramic(std::nullopt);
            }
            break;
        }
        case CaseChange::PLAN: {
            const auto& plan = case_->plan();
            if (plan) {
                for (auto* s : V.slices) s->setCenter(plan->entry_mm);
            }
            V.view3d->setPlan(plan);
            for (auto* s : V.slices) s->setPlan(plan);
            if (plan) {
                V.panoramic->setPlan(std::make_pair(plan->entry_mm, plan->apex_mm));
            } else {
                V.panoramic->setPlan(std::nullopt);
            }
            break;
        }
        case CaseChange::INSTRUMENT: break;
        case CaseChange::REGISTRATION: {
            const auto& reg = case_->registration();
            const auto& fiducials = reg.points_mm;  // the tube's fiducials and the landmarks added
            std::vector<bool> touched;
            for (std::size_t k = 0; k < fiducials.size(); ++k) {
                touched.push_back(k < reg.touched_mm.size() && reg.touched_mm[k]);
            }
            V.view3d->setFiducials(fiducials, touched);
            if (reg.result) {
                V.status->setRegistration(reg.result->fre_rms_mm, reg.predicted_tre_mm);
                // The reference template's markers, now in the image frame.
                std::vector<Eigen::Vector3d> markers;
                for (const auto& t : tracking_->site().tools) {
                    if (t.name != tracking_->referenceTool()) continue;
                    for (const auto& m : t.markers) markers.push_back(reg.result->moving_to_fixed.matrix() * m);
                }
                V.view3d->setReference(markers);
            } else {
                V.status->setRegistration(std::nullopt, std::nullopt);
                if (reg.refusal.empty()) V.view3d->setReference({});
            }
            break;
        }
        case CaseChange::VERIFICATION: {
            const auto& v = case_->verification();
            if (!v) {
                V.view3d->setDrilledPath(std::nullopt);
                break;
            }
            V.view3d->setDrilledPath(std::make_pair(v->actual_entry_mm, v->actual_apex_mm), case_->drilledPath());
            // From the side of the planned axis, entry up: the hole and the plan side by side.
            const Eigen::Vector3d axis = (case_->plan()->apex_mm - case_->plan()->entry_mm).normalized();
            V.view3d->focusOn(0.5 * (v->actual_entry_mm + v->actual_apex_mm), 35.0, axis);
            break;
        }
    }
}

void MainWindow::refresh() {
    const auto snap = tracking_->snapshot();
    if (was_running_ && !snap.running) {
        say(QString::fromStdString("Tracker lost: " + (snap.error.empty() ? std::string("stopped") : snap.error) +
                                   ". Poses are no longer live; check the tracker's cable and power, then press "
                                   "\"Reconnect tracker\"."),
            true);
    }
    was_running_ = snap.running;
    soundAlarm(snap);
    const auto drill = drillInImage(snap);
    views_.view3d->setDrill(drill);
    followTip(drill);
    std::optional<navigation::PlannedAxis> planned;
    if (case_ && case_->plan()) planned = navigation::PlannedAxis{case_->plan()->entry_mm, case_->plan()->apex_mm};
    views_.target->setGuidance(snap.navigation, planned ? &*planned : nullptr);
    if (views_.view3d->renderIfChanged()) {
        // The pose of this snapshot's frame is drawn; its latency is taken when the render is on screen.
        const bool live = drill && snap.frame_time != SteadyClock::time_point{};
        meter_.drawn(live ? std::make_optional(std::make_pair(snap.frame_time, snap.latency_ms)) : std::nullopt);
    }
    // Slow-changing panels at ~6 Hz.
    if (++status_tick_ % 10 == 0) {
        views_.status->update(snap, displayFps(), screenLatencyMs());
        if (const auto e = alarm_sound_->error(); !e.empty() && e != sound_error_said_) {
            sound_error_said_ = e;
            say(QString::fromStdString("Alarm sound not available: " + e + " (alarms are shown, but silent)"), true);
        }
        const auto events = tracking_->eventsSince(event_seq_);
        if (!events.empty()) event_seq_ = events.back().seq;
        views_.status->addEvents(events);
        page(current_)->refreshSlow();
    }
    if (case_) {
        for (auto* s : steps_) s->refresh(snap, s->step() == current_);
    }
}

void MainWindow::soundAlarm(const TrackingSnapshot& snap) {
    // While navigating, with an alarm of the navigation engine or the tracker down.
    bool alarm = false;
    if (tracking_->navigating()) {
        alarm = !snap.running;
        if (snap.navigation) {
            alarm = alarm || snap.navigation->state == navigation::GuidanceState::INVALID;
            for (const auto& a : snap.navigation->alarms) alarm = alarm || a.severity == kernel::Severity::Alarm;
        }
    }
    // And from a verification landmark beyond the limit, until the registration is redone.
    if (case_ && !case_->registration().checks.empty() && case_->registration().checks.back().alarm) alarm = true;
    alarm_sound_->setActive(alarm);
}

std::optional<DrillPose> MainWindow::drillInImage(const TrackingSnapshot& snap) {
    // Only from fresh, usable poses of both tools (and not in the verify step: the drilled hole is what is
    // looked at there).
    const RegistrationResult* reg = case_ && case_->registration().result ? &*case_->registration().result : nullptr;
    const auto* hp = snap.tool(tracking_->instrumentTool());
    const auto* ref = snap.tool(tracking_->referenceTool());
    const bool nav_invalid = snap.navigation && snap.navigation->state == navigation::GuidanceState::INVALID;
    if (!case_ || !reg || !case_->instrument() || !hp || !ref || !hp->pose || !ref->pose || !snap.running ||
        nav_invalid || current_ == Step::VERIFY) {
        return std::nullopt;
    }
    // The navigator's chain, each transform with its frames (the registration reference -> image, the poses
    // "<tool>" -> "tracker", the instrument's tip in its tool's frame): one that does not close shows no drill.
    try {
        const auto& instrument = *case_->instrument();
        const RigidTransform instrument_to_image =
            navigation::instrumentToImage(reg->moving_to_fixed, *ref->pose, *hp->pose, tracking_->referenceTool());
        navigation::instrumentTip(instrument_to_image, instrument);  // the tip is in the posed tool's frame
        DrillPose d;
        d.instrument_to_image = instrument_to_image.matrix();  // the view's (VTK) matrix
        d.tip_mm = instrument.tip_mm;
        d.axis = instrument.axis;
        d.degraded = hp->status != ToolStatus::OK || ref->status != ToolStatus::OK;
        return d;
    } catch (const FrameMismatchError& e) {
        const QString why = QString::fromStdString(std::string("Drill not shown, frame mismatch: ") + e.what());
        if (last_message_ != why) say(why, true);
        return std::nullopt;
    }
}

void MainWindow::followTip(const std::optional<DrillPose>& drill) {
    if (!drill || (current_ != Step::NAVIGATE && current_ != Step::REGISTER)) {
        slice_tip_.reset();
        for (auto* s : views_.slices) s->setTip(std::nullopt);
        views_.panoramic->setTip(std::nullopt);
        return;
    }
    const Eigen::Vector3d tip = drill->instrument_to_image * drill->tip_mm;
    const Eigen::Vector3d axis = (drill->instrument_to_image.linear() * drill->axis).normalized();
    // The slices and the panoramic follow the tip at most at half the display rate, and only when the tip
    // moved by more than a slice pixel (0.17 mm) or the axis by 0.5 deg: reslicing three planes and
    // repainting them costs more than the 3D render.
    const bool moved = !slice_tip_ || (tip - slice_tip_->first).norm() > 0.2 ||
                       axis.dot(slice_tip_->second) < std::cos(0.5 * 3.14159265358979 / 180.0);
    if (status_tick_ % 2 != 0 || !moved) return;
    slice_tip_ = std::make_pair(tip, axis);
    for (auto* s : views_.slices) {
        if (current_ == Step::NAVIGATE) s->setCenter(tip);
        s->setTip(std::make_pair(tip, axis));
    }
    views_.panoramic->setTip(tip);
}

bool MainWindow::saveScreenshot(const std::filesystem::path& file) {
    refresh();
    views_.status->update(tracking_->snapshot(), displayFps(), screenLatencyMs());
    views_.status->addEvents(tracking_->eventsSince(event_seq_));
    if (const auto events = tracking_->eventsSince(event_seq_); !events.empty()) event_seq_ = events.back().seq;
    QApplication::processEvents();  // lays out rows the status panel just added
    std::filesystem::create_directories(file.parent_path());
    return grab().save(QString::fromStdString(file.string()));
}

void MainWindow::waitFrames(int frames) {
    const auto start = tracking_->snapshot().frames;
    QElapsedTimer t;
    t.start();
    while (tracking_->snapshot().frames < start + static_cast<std::uint64_t>(frames) && t.elapsed() < 20000) {
        QApplication::processEvents(QEventLoop::AllEvents, 10);
    }
}

bool MainWindow::qaPrepareNavigation(const std::filesystem::path& phantom_dir, std::string* error) {
    if (!qa_) {
        *error = "not a QA site";
        return false;
    }
    try {
        if (!case_->image()) {
            if (!std::filesystem::exists(phantom_dir / "truth.json")) {
                phantom::PhantomOptions po;
                phantom::writePhantom(phantom::generateJawPhantom(po), phantom_dir);
            }
            case_->loadImage(phantom_dir / "dicom");
            caseChanged(CaseChange::IMAGE);
            case_->completeLoadImage();
        }
        if (!case_->plan()) {
            const auto s = case_->suggestedPlan("GBL-3.3x8");
            if (!s) throw std::runtime_error("no phantom truth beside the CBCT");
            case_->setPlan("GBL-3.3x8", s->first, s->second);
            caseChanged(CaseChange::PLAN);
            case_->completePlan();
        }
        if (!case_->instrument()) {
            qa_->pivot();
            waitFrames(5);
            tracking_->startRecording();
            waitFrames(200);
            const auto rec = tracking_->stopRecording();
            for (const auto& t : tracking_->site().tools) {
                if (t.name == tracking_->instrumentTool()) case_->calibratePivot(rec.instrument_poses, t);
            }
            caseChanged(CaseChange::INSTRUMENT);
            case_->completeCalibration();
        }
        if (!case_->registration().result) {
            const auto& img = *case_->image();
            for (std::size_t k = 0; k < img.fiducials_mm.size(); ++k) {
                qa_->touch(img.truth ? img.truth->fiducials_mm[k] : img.fiducials_mm[k], 0.05, static_cast<unsigned>(k + 1));
                waitFrames(3);
                tracking_->startRecording();
                waitFrames(10);
                case_->touchFiducial(k, tracking_->stopRecording().instrument_in_reference);
            }
            caseChanged(CaseChange::REGISTRATION);
            case_->completeRegistration();
        }
        refreshSteps();
        showStep(Step::NAVIGATE);
        navigate_->start();
        return true;
    } catch (const std::exception& e) {
        *error = e.what();
        return false;
    }
}

}  // namespace trident::gui
