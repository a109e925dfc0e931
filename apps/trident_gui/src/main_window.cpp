#include "main_window.hpp"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QEventLoop>
#include <QFileDialog>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QProgressBar>
#include <QPushButton>
#include <QRadioButton>
#include <QScrollArea>
#include <QSplitter>
#include <QStackedWidget>
#include <QTableWidget>
#include <QTimer>
#include <QToolBar>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <spdlog/spdlog.h>

#include "trident/instrument_calibration/refusal.hpp"
#include "trident/phantom/phantom.hpp"
#include "trident/planning/plan.hpp"

namespace trident::gui {

using navigation::Step;

namespace {

QString fmt(double v, int prec = 2) { return QString::number(v, 'f', prec); }
QString fmt(const Eigen::Vector3d& v) { return QString("(%1, %2, %3)").arg(fmt(v.x(), 1), fmt(v.y(), 1), fmt(v.z(), 1)); }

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

QPushButton* button(const QString& text, const char* name, QWidget* parent) {
    auto* b = new QPushButton(text, parent);
    b->setObjectName(name);
    return b;
}

// A label that warns: white on red.
constexpr const char* kAlarmStyle = "color: white; background: #a02020; padding: 4px;";

// A point collected from a recording: 15 frames with both tools seen, or 90 frames at most.
bool collected(const Recording& rec) {
    return rec.instrument_in_reference.size() >= 15 || rec.frames >= 90;
}

QDoubleSpinBox* coordinate(const char* name, QWidget* parent) {
    auto* s = new QDoubleSpinBox(parent);
    s->setObjectName(name);
    s->setRange(-500, 500);
    s->setDecimals(2);
    s->setSingleStep(0.5);
    return s;
}

}  // namespace

struct MainWindow::Pages {
    // Load image
    QLineEdit* dicom_path = nullptr;
    QTreeWidget* series = nullptr;
    QListWidget* warnings = nullptr;
    QLabel* image_summary = nullptr;
    // Plan
    QComboBox* implant = nullptr;
    std::array<QDoubleSpinBox*, 3> entry{}, apex{};
    QRadioButton* click_entry = nullptr;
    QRadioButton* click_apex = nullptr;
    QListWidget* findings = nullptr;
    // Calibrate
    QProgressBar* pivot_progress = nullptr;
    QLabel* pivot_label = nullptr;
    QLabel* calibration = nullptr;
    QPushButton* pivot_start = nullptr;
    QPushButton* pivot_stop = nullptr;
    QComboBox* pivot_target = nullptr;  // 0: mounted drill (tip), 1: short ball drill, 2: long ball drill
    QDoubleSpinBox* short_length = nullptr;
    QDoubleSpinBox* long_length = nullptr;
    QDoubleSpinBox* mounted_length = nullptr;  // 0: the long drill's tip
    QLabel* axis_drill = nullptr;
    QPushButton* axis_drill_button = nullptr;
    // Register
    QComboBox* method = nullptr;  // the site's point registration methods
    QTableWidget* fiducials = nullptr;
    QLabel* registration = nullptr;
    std::array<QDoubleSpinBox*, 3> landmark{};  // verification landmark, image frame
    QLabel* verification = nullptr;
    QCheckBox* auto_collect = nullptr;  // a live touch collects the selected fiducial
    QLabel* touch = nullptr;            // the live touch: in progress, taken
    // Navigate
    QLabel* path = nullptr;
    QPushButton* nav_start = nullptr;
    // Verify
    QTableWidget* report = nullptr;
    // QA
    QGroupBox* qa = nullptr;
    QDoubleSpinBox* qa_lateral = nullptr;
    QDoubleSpinBox* qa_angle = nullptr;
    QCheckBox* qa_disconnect = nullptr;
};

MainWindow::MainWindow(std::unique_ptr<TrackingService> tracking, const std::filesystem::path& case_dir, QWidget* parent)
    : QMainWindow(parent), tracking_(std::move(tracking)), pages_(std::make_unique<Pages>()) {
    clock_.start();
    setWindowTitle(QString("Trident — %1").arg(QString::fromStdString(tracking_->site().name)));
    std::string why;
    qa_ = QaDriver::forSite(tracking_->site(), tracking_->instrumentTool(), tracking_->referenceTool(), &why);
    alarm_sound_ = std::make_unique<AlarmSound>(tracking_->site().gui);
    live_touches_ = std::make_unique<LiveTouches>(tracking_->instrumentTool(), tracking_->referenceTool());
    buildUi();
    try {
        const auto& roles = tracking_->session().roles();
        case_ = std::make_unique<CaseModel>(case_dir, &roles);
        case_->setRegistrationLimits(roles.registrationLimits());
        for (const auto& m : case_->registrationMethods()) pages_->method->addItem(QString::fromStdString(m));
        pages_->method->setCurrentText(QString::fromStdString(case_->registrationMethod()));
        const auto problems = case_->restore();
        pages_->method->setCurrentText(QString::fromStdString(case_->registrationMethod()));
        for (const auto& p : problems) say(QString::fromStdString("could not restore " + p), true);
        if (case_->image()) onImageLoaded();
        if (case_->plan()) onPlanChanged();
        if (case_->instrument()) onInstrumentChanged();
        if (case_->registration().result) onRegistrationChanged();
        if (case_->verification()) showVerification();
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
    view3d_->onPresented([this] {
        ++display_frames_;
        const qint64 now_ms = clock_.elapsed();
        render_times_.push_back(now_ms);
        while (!render_times_.empty() && now_ms - render_times_.front() > 1000) render_times_.pop_front();
        // Capture -> on screen, for renders that drew a live pose.
        if (drawn_frame_) {
            const double ms =
                std::chrono::duration<double, std::milli>(SteadyClock::now() - drawn_frame_->first).count();
            screen_latency_.emplace_back(now_ms, ms);
            if (latency_samples_.size() < 100000) {
                latency_samples_.push_back(ms);
                tracking_latency_samples_.push_back(drawn_frame_->second);
            }
            drawn_frame_.reset();
        }
        while (!screen_latency_.empty() && now_ms - screen_latency_.front().first > 1000) screen_latency_.pop_front();
    });
    auto* timer = new QTimer(this);
    timer->setTimerType(Qt::PreciseTimer);
    connect(timer, &QTimer::timeout, this, [this] { refresh(); });
    timer->start(15);
}

MainWindow::~MainWindow() { tracking_->stop(); }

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
    toolbar->addAction("Reset 3D view", this, [this] { view3d_->resetCamera(); });

    auto* split = new QSplitter(this);
    setCentralWidget(split);

    // Workflow panel.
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
    auto& P = *pages_;

    // 1. Load image.
    {
        auto* page = new QWidget;
        auto* v = new QVBoxLayout(page);
        auto* row = new QHBoxLayout;
        P.dicom_path = new QLineEdit(page);
        P.dicom_path->setObjectName("dicomPath");
        P.dicom_path->setPlaceholderText("DICOM folder");
        row->addWidget(P.dicom_path, 1);
        auto* browse = button("Browse…", "browseButton", page);
        row->addWidget(browse);
        v->addLayout(row);
        auto* scan = button("Scan folder", "scanButton", page);
        v->addWidget(scan);
        P.series = new QTreeWidget(page);
        P.series->setObjectName("seriesList");
        P.series->setHeaderLabels({"Series", "Slices", "Size", "Voxel mm", "Status"});
        P.series->setRootIsDecorated(false);
        P.series->setMaximumHeight(110);
        v->addWidget(P.series);
        auto* load = button("Load series", "loadButton", page);
        v->addWidget(load);
        P.image_summary = new QLabel(page);
        P.image_summary->setObjectName("imageSummary");
        P.image_summary->setWordWrap(true);
        v->addWidget(P.image_summary);
        v->addWidget(new QLabel("Loader warnings:", page));
        P.warnings = new QListWidget(page);
        P.warnings->setObjectName("imageWarnings");
        v->addWidget(P.warnings, 1);
        auto* accept = button("Accept image", "acceptImageButton", page);
        v->addWidget(accept);
        pages_stack_->addWidget(page);
        connect(browse, &QPushButton::clicked, this, [this] {
            const QString dir = QFileDialog::getExistingDirectory(this, "DICOM folder", pages_->dicom_path->text());
            if (!dir.isEmpty()) pages_->dicom_path->setText(dir);
        });
        connect(scan, &QPushButton::clicked, this, [this] {
            auto& Q = *pages_;
            Q.series->clear();
            try {
                const auto result = CaseModel::scanFolder(Q.dicom_path->text().toStdString());
                for (const auto& s : result.series) {
                    auto* item = new QTreeWidgetItem(
                        {QString::fromStdString(s.description.empty() ? s.series_uid : s.description), QString::number(s.slices),
                         QString("%1×%2×%3").arg(s.dims.x()).arg(s.dims.y()).arg(s.dims.z()),
                         QString("%1 %2 %3").arg(fmt(s.spacing.x()), fmt(s.spacing.y()), fmt(s.spacing.z())),
                         s.refusal.empty() ? (s.warnings.empty() ? "ok" : QString("%1 warnings").arg(s.warnings.size()))
                                           : "refused: " + QString::fromStdString(s.refusal)});
                    item->setData(0, Qt::UserRole, QString::fromStdString(s.series_uid));
                    Q.series->addTopLevelItem(item);
                }
                if (Q.series->topLevelItemCount() > 0) Q.series->setCurrentItem(Q.series->topLevelItem(0));
                say(QString("%1 series found").arg(result.series.size()));
            } catch (const std::exception& e) {
                say(QString("Cannot read the CBCT folder: %1").arg(e.what()), true);
            }
        });
        connect(load, &QPushButton::clicked, this, [this] {
            auto& Q = *pages_;
            const QString uid = Q.series->currentItem() ? Q.series->currentItem()->data(0, Qt::UserRole).toString() : "";
            try {
                QApplication::setOverrideCursor(Qt::WaitCursor);
                case_->loadImage(Q.dicom_path->text().toStdString(), uid.toStdString());
                QApplication::restoreOverrideCursor();
                onImageLoaded();
                say("CBCT loaded");
            } catch (const std::exception& e) {
                QApplication::restoreOverrideCursor();
                say(QString("Cannot load the CBCT: %1").arg(e.what()), true);
            }
        });
        connect(accept, &QPushButton::clicked, this, [this] {
            try {
                case_->completeLoadImage();
                stepDone(Step::LOAD_IMAGE);
            } catch (const std::exception& e) {
                say(e.what(), true);
            }
        });
    }

    // 2. Plan.
    {
        auto* page = new QWidget;
        auto* v = new QVBoxLayout(page);
        auto* form = new QFormLayout;
        P.implant = new QComboBox(page);
        P.implant->setObjectName("implantCombo");
        form->addRow("Implant", P.implant);
        auto* entry_row = new QHBoxLayout;
        auto* apex_row = new QHBoxLayout;
        const char* en[] = {"entryX", "entryY", "entryZ"};
        const char* an[] = {"apexX", "apexY", "apexZ"};
        for (int i = 0; i < 3; ++i) {
            P.entry[static_cast<std::size_t>(i)] = coordinate(en[i], page);
            P.apex[static_cast<std::size_t>(i)] = coordinate(an[i], page);
            entry_row->addWidget(P.entry[static_cast<std::size_t>(i)]);
            apex_row->addWidget(P.apex[static_cast<std::size_t>(i)]);
        }
        form->addRow("Entry (mm)", entry_row);
        form->addRow("Apex (mm)", apex_row);
        v->addLayout(form);
        auto* click_row = new QHBoxLayout;
        click_row->addWidget(new QLabel("Click in a slice sets:", page));
        P.click_entry = new QRadioButton("entry", page);
        P.click_entry->setObjectName("clickEntry");
        P.click_apex = new QRadioButton("apex", page);
        P.click_apex->setObjectName("clickApex");
        P.click_entry->setChecked(true);
        click_row->addWidget(P.click_entry);
        click_row->addWidget(P.click_apex);
        v->addLayout(click_row);
        auto* buttons = new QHBoxLayout;
        auto* suggest = button("Phantom site 46", "suggestButton", page);
        auto* check = button("Check plan", "checkPlanButton", page);
        buttons->addWidget(suggest);
        buttons->addWidget(check);
        v->addLayout(buttons);
        v->addWidget(new QLabel("Safety findings:", page));
        P.findings = new QListWidget(page);
        P.findings->setObjectName("findingsList");
        P.findings->setWordWrap(true);
        v->addWidget(P.findings, 1);
        auto* accept = button("Accept plan", "acceptPlanButton", page);
        v->addWidget(accept);
        pages_stack_->addWidget(page);
        connect(P.click_apex, &QRadioButton::toggled, this, [this](bool on) { click_sets_apex_ = on; });
        connect(suggest, &QPushButton::clicked, this, [this] {
            auto& Q = *pages_;
            const auto s = case_->suggestedPlan(Q.implant->currentText().toStdString());
            if (!s) {
                say("No phantom truth beside this CBCT: place entry and apex by clicking in the slices", true);
                return;
            }
            for (std::size_t i = 0; i < 3; ++i) {
                Q.entry[i]->setValue(s->first(static_cast<int>(i)));
                Q.apex[i]->setValue(s->second(static_cast<int>(i)));
            }
            Q.entry[0]->parentWidget()->findChild<QPushButton*>("checkPlanButton")->click();
        });
        connect(check, &QPushButton::clicked, this, [this] {
            auto& Q = *pages_;
            Eigen::Vector3d e, a;
            for (std::size_t i = 0; i < 3; ++i) {
                e(static_cast<int>(i)) = Q.entry[i]->value();
                a(static_cast<int>(i)) = Q.apex[i]->value();
            }
            try {
                case_->setPlan(Q.implant->currentText().toStdString(), e, a);
                onPlanChanged();
                say(QString("Plan checked: %1").arg(QString::fromStdString(planning::worstSeverity(*case_->plan()))));
            } catch (const std::exception& ex) {
                say(QString("Plan refused: %1").arg(ex.what()), true);
            }
        });
        connect(accept, &QPushButton::clicked, this, [this] {
            try {
                case_->completePlan();
                stepDone(Step::PLAN);
            } catch (const std::exception& e) {
                say(e.what(), true);
            }
        });
    }

    // 3. Calibrate instrument.
    {
        auto* page = new QWidget;
        auto* v = new QVBoxLayout(page);
        auto* info = new QLabel("Put the drill's ball tip in the calibration pit, record, and rotate the handpiece "
                                "about it (cone of about ±20°, all round).", page);
        info->setWordWrap(true);
        v->addWidget(info);
        auto* target_row = new QHBoxLayout;
        target_row->addWidget(new QLabel("Drill in the chuck:", page));
        P.pivot_target = new QComboBox(page);
        P.pivot_target->setObjectName("pivotTarget");
        P.pivot_target->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
        P.pivot_target->setMinimumContentsLength(16);
        P.pivot_target->addItems({"mounted drill: tip (axis from the tool file)", "short ball drill (l1): axis",
                                  "long ball drill (l2): axis"});
        target_row->addWidget(P.pivot_target, 1);
        v->addLayout(target_row);
        P.pivot_start = button("Start pivot recording", "pivotStartButton", page);
        P.pivot_stop = button("Stop and calibrate", "pivotStopButton", page);
        P.pivot_stop->setEnabled(false);
        v->addWidget(P.pivot_start);
        P.pivot_progress = new QProgressBar(page);
        P.pivot_progress->setObjectName("pivotProgress");
        P.pivot_progress->setRange(0, 100);
        v->addWidget(P.pivot_progress);
        P.pivot_label = new QLabel(page);
        P.pivot_label->setObjectName("pivotLabel");
        P.pivot_label->setWordWrap(true);
        v->addWidget(P.pivot_label);
        v->addWidget(P.pivot_stop);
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
        P.short_length = length("shortLength", 20.0);
        P.long_length = length("longLength", 32.0);
        P.mounted_length = length("mountedLength", 0.0);
        P.mounted_length->setSpecialValueText("= long drill");
        auto* lengths = new QGridLayout;
        lengths->addWidget(new QLabel("short l1", ad), 0, 0);
        lengths->addWidget(P.short_length, 0, 1);
        lengths->addWidget(new QLabel("long l2", ad), 0, 2);
        lengths->addWidget(P.long_length, 0, 3);
        lengths->addWidget(new QLabel("surgery drill l3", ad), 1, 0, 1, 2);
        lengths->addWidget(P.mounted_length, 1, 3);
        adl->addLayout(lengths);
        P.axis_drill = new QLabel("short drill: not recorded\nlong drill: not recorded", ad);
        P.axis_drill->setObjectName("axisDrillLabel");
        P.axis_drill->setWordWrap(true);
        adl->addWidget(P.axis_drill);
        P.axis_drill_button = button("Calibrate axis and drill", "axisDrillButton", ad);
        P.axis_drill_button->setEnabled(false);
        adl->addWidget(P.axis_drill_button);
        adl->setContentsMargins(6, 4, 6, 4);
        adl->setSpacing(3);
        v->addWidget(ad);
        P.calibration = new QLabel(page);
        P.calibration->setObjectName("calibrationResult");
        P.calibration->setWordWrap(true);
        v->addWidget(P.calibration);
        auto* load = button("Load instrument file…", "loadInstrumentButton", page);
        auto* accept = button("Accept calibration", "acceptCalibrationButton", page);
        auto* buttons = new QHBoxLayout;
        buttons->addWidget(load);
        buttons->addWidget(accept);
        v->addStretch(1);
        v->addLayout(buttons);
        // The page is the tallest: it scrolls rather than squeezing its rows on small screens.
        auto* scroll = new QScrollArea;
        scroll->setWidget(page);
        scroll->setWidgetResizable(true);
        scroll->setFrameShape(QFrame::NoFrame);
        scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
        pages_stack_->addWidget(scroll);
        connect(P.pivot_start, &QPushButton::clicked, this, [this] {
            tracking_->startRecording();
            pivot_recording_ = true;
            pages_->pivot_start->setEnabled(false);
            pages_->pivot_stop->setEnabled(true);
            say("Recording the pivot…");
        });
        connect(P.pivot_stop, &QPushButton::clicked, this, [this] {
            pivot_recording_ = false;
            pages_->pivot_start->setEnabled(true);
            pages_->pivot_stop->setEnabled(false);
            const auto rec = tracking_->stopRecording();
            const ToolDefinition* tool = instrumentTool();
            if (!tool) {
                say("The site has no instrument tool", true);
                return;
            }
            const int target = pages_->pivot_target->currentIndex();
            try {
                if (target == 0) {
                    case_->calibratePivot(rec.instrument_poses, *tool);
                    onInstrumentChanged();
                    say("Pivot calibrated");
                } else {
                    const auto which = target == 1 ? BallDrill::SHORT : BallDrill::LONG;
                    const auto& r = case_->setBallDrillPivot(which, rec.instrument_poses);
                    say(QString("%1 ball drill calibrated: pivot RMS %2 mm")
                            .arg(target == 1 ? "Short" : "Long", fmt(r.rms_mm, 3)));
                    // Next: the long drill after the short one.
                    if (target == 1 && !case_->ballDrillPivot(BallDrill::LONG)) pages_->pivot_target->setCurrentIndex(2);
                }
            } catch (const std::exception& e) {
                say(QString("Pivot calibration refused: %1").arg(e.what()), true);
            }
            const auto line = [&](BallDrill b, const char* name) {
                const auto& p = case_->ballDrillPivot(b);
                return p ? QString("%1: %2 mm, RMS %3").arg(name, fmt(p->tip_offset_mm), fmt(p->rms_mm, 3))
                         : QString("%1: not recorded").arg(name);
            };
            pages_->axis_drill->setText(line(BallDrill::SHORT, "short") + "\n" + line(BallDrill::LONG, "long"));
            pages_->axis_drill_button->setEnabled(case_->ballDrillPivot(BallDrill::SHORT) &&
                                                  case_->ballDrillPivot(BallDrill::LONG));
        });
        connect(P.axis_drill_button, &QPushButton::clicked, this, [this] {
            const ToolDefinition* tool = instrumentTool();
            if (!tool) return say("The site has no instrument tool", true);
            AxisDrillSettings settings;
            settings.short_length_mm = pages_->short_length->value();
            settings.long_length_mm = pages_->long_length->value();
            if (pages_->mounted_length->value() > 0) settings.mounted_length_mm = pages_->mounted_length->value();
            try {
                const auto& r = case_->calibrateAxisAndDrill(settings, *tool);
                onInstrumentChanged();
                say(QString("Axis and drill calibrated: tip distance %1 mm (length mismatch %2 mm), drill fit %3 mm")
                        .arg(fmt(r.axis.tip_distance_mm), fmt(r.axis.length_mismatch_mm, 3), fmt(r.drill.fre_mm, 3)));
            } catch (const std::exception& e) {
                say(QString("Axis and drill calibration refused: %1").arg(e.what()), true);
            }
        });
        connect(load, &QPushButton::clicked, this, [this] {
            const QString f = QFileDialog::getOpenFileName(this, "Instrument file", {}, "JSON (*.json)");
            if (f.isEmpty()) return;
            try {
                case_->loadInstrument(f.toStdString());
                onInstrumentChanged();
            } catch (const std::exception& e) {
                say(e.what(), true);
            }
        });
        connect(accept, &QPushButton::clicked, this, [this] {
            try {
                case_->completeCalibration();
                say(QString("Instrument saved to %1").arg(QString::fromStdString(case_->instrumentFile().string())));
                stepDone(Step::CALIBRATE_INSTRUMENT);
            } catch (const std::exception& e) {
                say(e.what(), true);
            }
        });
    }

    // 4. Register.
    {
        auto* page = new QWidget;
        auto* v = new QVBoxLayout(page);
        auto* info = new QLabel("Touch the selected fiducial of the locating tube with the drill tip and collect. "
                                "Redo a point by selecting it and collecting again.", page);
        info->setWordWrap(true);
        v->addWidget(info);
        auto* method_row = new QHBoxLayout;
        method_row->addWidget(new QLabel("Registration method (site):", page));
        P.method = new QComboBox(page);
        P.method->setObjectName("registrationMethod");
        method_row->addWidget(P.method, 1);
        v->addLayout(method_row);
        connect(P.method, &QComboBox::currentTextChanged, this, [this](const QString& name) {
            if (!case_ || name.isEmpty() || name.toStdString() == case_->registrationMethod()) return;
            try {
                case_->setRegistrationMethod(name.toStdString());
                spdlog::info("registration method: {}", name.toStdString());
                onRegistrationChanged();
            } catch (const std::exception& e) {
                say(e.what(), true);
            }
        });
        P.fiducials = new QTableWidget(0, 3, page);
        P.fiducials->setObjectName("fiducialTable");
        P.fiducials->setHorizontalHeaderLabels({"Image position (mm)", "Collected", "FRE (mm)"});
        P.fiducials->horizontalHeader()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
        P.fiducials->horizontalHeader()->setStretchLastSection(true);
        P.fiducials->setSelectionBehavior(QAbstractItemView::SelectRows);
        P.fiducials->setSelectionMode(QAbstractItemView::SingleSelection);
        P.fiducials->setEditTriggers(QAbstractItemView::NoEditTriggers);
        v->addWidget(P.fiducials, 1);
        auto* row = new QHBoxLayout;
        auto* collect = button("Collect selected", "collectButton", page);
        auto* forget = button("Forget selected", "forgetButton", page);
        row->addWidget(collect);
        row->addWidget(forget);
        v->addLayout(row);
        P.auto_collect = new QCheckBox("Collect the selected fiducial when the tip rests on it", page);
        P.auto_collect->setObjectName("autoCollect");
        v->addWidget(P.auto_collect);
        P.touch = new QLabel(page);
        P.touch->setObjectName("touchLabel");
        v->addWidget(P.touch);
        const auto arm = [this] { touch_armed_after_s_ = live_touches_->lastSampleS(); };
        connect(P.auto_collect, &QCheckBox::toggled, this, arm);
        connect(P.fiducials, &QTableWidget::itemSelectionChanged, this, arm);
        P.registration = new QLabel(page);
        P.registration->setObjectName("registrationLabel");
        P.registration->setWordWrap(true);
        v->addWidget(P.registration);
        auto* check = new QGroupBox("Verify at a landmark not used (image mm)", page);
        auto* cv = new QHBoxLayout(check);
        for (int i = 0; i < 3; ++i) {
            P.landmark[static_cast<std::size_t>(i)] = coordinate(std::array{"landmarkX", "landmarkY", "landmarkZ"}[static_cast<std::size_t>(i)], check);
            cv->addWidget(P.landmark[static_cast<std::size_t>(i)]);
        }
        auto* touch_landmark = button("Touch landmark", "verifyLandmarkButton", check);
        cv->addWidget(touch_landmark);
        v->addWidget(check);
        P.verification = new QLabel(page);
        P.verification->setObjectName("verificationLabel");
        P.verification->setWordWrap(true);
        v->addWidget(P.verification);
        auto* accept = button("Accept registration", "acceptRegistrationButton", page);
        v->addWidget(accept);
        pages_stack_->addWidget(page);
        connect(touch_landmark, &QPushButton::clicked, this, [this] {
            if (!case_->registration().result) {
                say("Register first: there is no registration to verify", true);
                return;
            }
            Eigen::Vector3d at;
            for (int i = 0; i < 3; ++i) at(i) = pages_->landmark[static_cast<std::size_t>(i)]->value();
            tracking_->startRecording();
            collecting_.reset();
            verifying_ = at;
            say("Touch the landmark and hold still…");
        });
        connect(collect, &QPushButton::clicked, this, [this] {
            const int r = pages_->fiducials->currentRow();
            if (r < 0) {
                say("Select a fiducial first", true);
                return;
            }
            if (!case_->instrument()) {
                say("Calibrate the instrument first", true);
                return;
            }
            tracking_->startRecording();
            collecting_ = static_cast<std::size_t>(r);
            say(QString("Collecting fiducial %1…").arg(r + 1));
        });
        connect(forget, &QPushButton::clicked, this, [this] {
            const int r = pages_->fiducials->currentRow();
            if (r < 0) return;
            case_->forgetFiducial(static_cast<std::size_t>(r));
            onRegistrationChanged();
        });
        connect(accept, &QPushButton::clicked, this, [this] {
            try {
                case_->completeRegistration();
                stepDone(Step::REGISTER);
            } catch (const std::exception& e) {
                say(e.what(), true);
            }
        });
    }

    // 5. Navigate.
    {
        auto* page = new QWidget;
        auto* v = new QVBoxLayout(page);
        P.nav_start = button("Start navigation", "navStartButton", page);
        auto* finish = button("Finish drilling", "navFinishButton", page);
        v->addWidget(P.nav_start);
        P.path = new QLabel("Drilled path: 0 points", page);
        P.path->setObjectName("pathLabel");
        v->addWidget(P.path);
        v->addWidget(finish);
        v->addStretch(1);
        pages_stack_->addWidget(page);
        connect(P.nav_start, &QPushButton::clicked, this, [this] { startNavigation(); });
        connect(finish, &QPushButton::clicked, this, [this] { finishNavigation(); });
    }

    // 6. Verify.
    {
        auto* page = new QWidget;
        auto* v = new QVBoxLayout(page);
        auto* compute = button("Compute deviation report", "computeReportButton", page);
        v->addWidget(compute);
        P.report = new QTableWidget(0, 2, page);
        P.report->setObjectName("reportTable");
        P.report->setHorizontalHeaderLabels({"Deviation", "Value"});
        P.report->horizontalHeader()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
        P.report->horizontalHeader()->setStretchLastSection(true);
        P.report->verticalHeader()->setVisible(false);
        P.report->setEditTriggers(QAbstractItemView::NoEditTriggers);
        v->addWidget(P.report, 1);
        auto* accept = button("Accept report", "acceptVerifyButton", page);
        v->addWidget(accept);
        pages_stack_->addWidget(page);
        connect(compute, &QPushButton::clicked, this, [this] {
            try {
                const auto& r = case_->verify();
                auto& T = *pages_->report;
                const std::vector<std::pair<QString, QString>> rows = {
                    {"Entry deviation", fmt(r.deviation.entry_mm) + " mm"},
                    {"Exit (apex) deviation", fmt(r.deviation.exit_mm) + " mm"},
                    {"Angle deviation", fmt(r.deviation.angle_deg) + "°"},
                    {"Depth (+ deeper)", fmt(r.deviation.depth_mm) + " mm"},
                    {"Lateral at entry", fmt(r.deviation.lateral_entry_mm) + " mm"},
                    {"Lateral at apex", fmt(r.deviation.lateral_exit_mm) + " mm"},
                    {"Path points / line RMS", QString("%1 / %2 mm").arg(r.points).arg(fmt(r.line_rms_mm))}};
                T.setRowCount(static_cast<int>(rows.size()));
                for (int i = 0; i < static_cast<int>(rows.size()); ++i) {
                    T.setItem(i, 0, new QTableWidgetItem(rows[static_cast<std::size_t>(i)].first));
                    T.setItem(i, 1, new QTableWidgetItem(rows[static_cast<std::size_t>(i)].second));
                }
                showVerification();
                say("Deviation report computed from the navigated drill path");
            } catch (const std::exception& e) {
                say(e.what(), true);
            }
        });
        connect(accept, &QPushButton::clicked, this, [this] {
            try {
                case_->completeVerify();
                stepDone(Step::VERIFY);
            } catch (const std::exception& e) {
                say(e.what(), true);
            }
        });
    }

    // QA console (QA sites only).
    P.qa = new QGroupBox("QA console: simulated operator", left);
    P.qa->setObjectName("qaConsole");
    {
        auto* g = new QGridLayout(P.qa);
        auto* rest = button("Rest", "qaRest", P.qa);
        auto* pivot = button("Pivot in pit", "qaPivot", P.qa);
        auto* pivot_short = button("Pivot short drill", "qaPivotShort", P.qa);
        auto* pivot_long = button("Pivot long drill", "qaPivotLong", P.qa);
        auto* touch = button("Touch fiducial", "qaTouch", P.qa);
        auto* touch_landmark = button("Touch landmark", "qaTouchLandmark", P.qa);
        auto* hover = button("Hover over entry", "qaHover", P.qa);
        auto* drill = button("Drill along plan", "qaDrill", P.qa);
        auto* wander = button("Wander", "qaWander", P.qa);
        P.qa_lateral = coordinate("qaLateral", P.qa);
        P.qa_lateral->setRange(-5, 5);
        P.qa_lateral->setSuffix(" mm");
        P.qa_angle = coordinate("qaAngle", P.qa);
        P.qa_angle->setRange(-20, 20);
        P.qa_angle->setSuffix("°");
        g->addWidget(rest, 0, 0);
        g->addWidget(pivot, 0, 1);
        g->addWidget(touch, 0, 2);
        g->addWidget(hover, 1, 0);
        g->addWidget(wander, 1, 1);
        g->addWidget(drill, 1, 2);
        g->addWidget(touch_landmark, 5, 0);
        g->addWidget(new QLabel("drill error: lateral", P.qa), 2, 0);
        g->addWidget(P.qa_lateral, 2, 1);
        g->addWidget(P.qa_angle, 2, 2);
        g->addWidget(pivot_short, 4, 0);
        g->addWidget(pivot_long, 4, 1);
        P.qa_disconnect = new QCheckBox("unplug tracker", P.qa);
        P.qa_disconnect->setObjectName("qaDisconnect");
        g->addWidget(P.qa_disconnect, 4, 2);
        connect(P.qa_disconnect, &QCheckBox::toggled, this, [this](bool on) {
            if (qa_) qa_->disconnectTracker(on);
        });
        // The QA hand puts a ball drill of length l in the chuck: its tip is (l - l3) along the true axis
        // from the true tip of the mounted drill (length l3: the surgery drill, or the long one).
        connect(pivot_short, &QPushButton::clicked, this,
                [this] { qa_->pivot(25.0, 3.0, pages_->short_length->value() - mountedLength()); });
        connect(pivot_long, &QPushButton::clicked, this,
                [this] { qa_->pivot(25.0, 3.0, pages_->long_length->value() - mountedLength()); });
        int col = 0;
        for (const char* cam : {"left", "middle", "right"}) {
            auto* cb = new QCheckBox(QString("block %1").arg(cam), P.qa);
            cb->setObjectName(QString("qaBlock_%1").arg(cam));
            g->addWidget(cb, 3, col++);
            connect(cb, &QCheckBox::toggled, this, [this, name = std::string(cam)](bool on) {
                if (qa_) qa_->blockCamera(name, on);
            });
        }
        connect(rest, &QPushButton::clicked, this, [this] { qa_->rest(); });
        connect(pivot, &QPushButton::clicked, this, [this] { qa_->pivot(); });
        connect(wander, &QPushButton::clicked, this, [this] { qa_->wander(); });
        connect(touch, &QPushButton::clicked, this, [this] {
            const int r = pages_->fiducials->currentRow();
            if (!case_->image() || r < 0 || r >= static_cast<int>(case_->image()->fiducials_mm.size())) {
                say("QA: select a fiducial in the register step", true);
                return;
            }
            // The simulated hand touches the bead's true centre when the phantom's truth is known.
            const auto& img = *case_->image();
            const auto target = img.truth && static_cast<std::size_t>(r) < img.truth->fiducials_mm.size()
                                    ? img.truth->fiducials_mm[static_cast<std::size_t>(r)]
                                    : img.fiducials_mm[static_cast<std::size_t>(r)];
            qa_->touch(target, 0.05, static_cast<unsigned>(r + 1));
        });
        connect(touch_landmark, &QPushButton::clicked, this, [this] {
            // The simulated hand touches the verification landmark given in the register step.
            Eigen::Vector3d at;
            for (int i = 0; i < 3; ++i) at(i) = pages_->landmark[static_cast<std::size_t>(i)]->value();
            qa_->touch(at, 0.05, 99);
        });
        connect(hover, &QPushButton::clicked, this, [this] {
            if (!case_->plan()) return say("QA: no plan", true);
            qa_->hover(case_->plan()->entry_mm, case_->plan()->apex_mm);
        });
        connect(drill, &QPushButton::clicked, this, [this] {
            if (!case_->plan()) return say("QA: no plan", true);
            const auto t = qa_->drill(case_->plan()->entry_mm, case_->plan()->apex_mm, pages_->qa_lateral->value(),
                                      pages_->qa_angle->value());
            say(QString("QA: drilling from %1 to %2 (truth)").arg(fmt(t.entry_mm), fmt(t.apex_mm)));
        });
    }
    P.qa->setVisible(qa_.has_value());
    lv->addWidget(P.qa);

    // Views: 3D and target on top, three slices below.
    auto* views = new QWidget(split);
    auto* grid = new QGridLayout(views);
    grid->setContentsMargins(2, 2, 2, 2);
    view3d_ = new View3D(views);
    view3d_->setObjectName("view3d");
    target_ = new TargetView(views);
    grid->addWidget(view3d_, 0, 0, 1, 2);
    grid->addWidget(target_, 0, 2);
    const SliceOrientation o[] = {SliceOrientation::AXIAL, SliceOrientation::CORONAL, SliceOrientation::SAGITTAL};
    for (int i = 0; i < 3; ++i) {
        slices_[static_cast<std::size_t>(i)] = new SliceView(o[i], views);
        slices_[static_cast<std::size_t>(i)]->setObjectName(QString("slice_%1").arg(toString(o[i])).toLower());
        grid->addWidget(slices_[static_cast<std::size_t>(i)], 1, i);
        slices_[static_cast<std::size_t>(i)]->onClick([this](const Eigen::Vector3d& p) {
            if (current_ != Step::PLAN) {
                for (auto* s : slices_) s->setCenter(p);
                return;
            }
            auto& Q = *pages_;
            auto& boxes = click_sets_apex_ ? Q.apex : Q.entry;
            for (std::size_t k = 0; k < 3; ++k) boxes[k]->setValue(p(static_cast<int>(k)));
            say(QString("%1 set to %2").arg(click_sets_apex_ ? "Apex" : "Entry", fmt(p)));
            if (!click_sets_apex_) Q.click_apex->setChecked(true);
        });
    }
    panoramic_ = new PanoramicView(views);
    grid->addWidget(panoramic_, 2, 0, 1, 3);
    grid->setRowStretch(2, 1);
    grid->setRowStretch(0, 3);
    grid->setRowStretch(1, 2);
    grid->setColumnStretch(0, 1);
    grid->setColumnStretch(1, 1);
    grid->setColumnStretch(2, 1);

    status_ = new StatusPanel(split);
    split->addWidget(left);
    split->addWidget(views);
    split->addWidget(status_);
    split->setStretchFactor(0, 0);
    split->setStretchFactor(1, 1);
    split->setStretchFactor(2, 0);
    left->setMinimumWidth(360);
    left->setMaximumWidth(440);
    status_->setMaximumWidth(330);
}

void MainWindow::refreshSteps() {
    if (!case_) return;
    const auto& wf = case_->workflow();
    for (int i = 0; i < 6; ++i) {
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
    view3d_->setSeeThrough(step == Step::VERIFY);
    step_list_->blockSignals(true);
    step_list_->setCurrentRow(static_cast<int>(step));
    step_list_->blockSignals(false);
    pages_stack_->setCurrentIndex(static_cast<int>(step));
    if (step == Step::PLAN && case_->plan()) {
        for (auto* s : slices_) s->setCenter(case_->plan()->entry_mm);
    }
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

void MainWindow::onImageLoaded() {
    const auto& img = *case_->image();
    auto& P = *pages_;
    P.dicom_path->setText(QString::fromStdString(img.dicom_dir.string()));
    P.warnings->clear();
    for (const auto& w : img.warnings) P.warnings->addItem(QString::fromStdString(w));
    if (img.warnings.empty()) P.warnings->addItem("(none)");
    P.image_summary->setText(QString("%1\n%2×%3×%4 voxels of %5 mm, HU %6..%7\nFiducials: %8 found, %9 ordered by the tube layout%10")
                                 .arg(QString::fromStdString(img.series.description))
                                 .arg(img.series.dims.x()).arg(img.series.dims.y()).arg(img.series.dims.z())
                                 .arg(fmt(img.series.spacing.x()))
                                 .arg(img.series.hu_min).arg(img.series.hu_max)
                                 .arg(img.beads_found).arg(img.fiducials_mm.size())
                                 .arg(img.truth ? "\nPhantom truth found: anatomy from truth.json" : ""));
    volume_ = makeVtkVolume(img.volume);
    view3d_->setVolume(volume_);
    view3d_->setFiducials(img.fiducials_mm, {});
    for (auto* s : slices_) {
        s->setVolume(volume_);
        s->setFiducials(img.fiducials_mm);
    }
    if (const auto arch = fitArch(*img.volume)) {
        panoramic_->setPanoramic(makePanoramic(*img.volume, *arch));
    } else {
        panoramic_->setPanoramic(std::nullopt);
    }
    P.implant->clear();
    for (const auto& e : case_->library()) P.implant->addItem(QString::fromStdString(e.spec.id));
    P.implant->setCurrentText("GBL-3.3x8");
    P.fiducials->setRowCount(static_cast<int>(img.fiducials_mm.size()));
    for (int i = 0; i < static_cast<int>(img.fiducials_mm.size()); ++i) {
        P.fiducials->setVerticalHeaderItem(i, new QTableWidgetItem(QString("F%1").arg(i + 1)));
        P.fiducials->setItem(i, 0, new QTableWidgetItem(fmt(img.fiducials_mm[static_cast<std::size_t>(i)])));
    }
    onRegistrationChanged();
}

void MainWindow::onPlanChanged() {
    const auto& plan = case_->plan();
    auto& P = *pages_;
    P.findings->clear();
    if (plan) {
        P.implant->setCurrentText(QString::fromStdString(plan->implant.id));
        for (std::size_t i = 0; i < 3; ++i) {
            P.entry[i]->setValue(plan->entry_mm(static_cast<int>(i)));
            P.apex[i]->setValue(plan->apex_mm(static_cast<int>(i)));
        }
        for (const auto& f : plan->findings) {
            auto* item = new QListWidgetItem(QString("%1 [%2] %3")
                                                 .arg(QString::fromStdString(f.severity).toUpper(),
                                                      QString::fromStdString(f.name), QString::fromStdString(f.message)));
            if (f.severity == "error") item->setForeground(QColor(230, 60, 60));
            if (f.severity == "warning") item->setForeground(QColor(230, 160, 30));
            P.findings->addItem(item);
        }
        for (auto* s : slices_) s->setCenter(plan->entry_mm);
    }
    view3d_->setPlan(plan);
    for (auto* s : slices_) s->setPlan(plan);
    if (plan) {
        panoramic_->setPlan(std::make_pair(plan->entry_mm, plan->apex_mm));
    } else {
        panoramic_->setPlan(std::nullopt);
    }
}

void MainWindow::onInstrumentChanged() {
    const auto& ins = case_->instrument();
    if (!ins) return;
    QString text = QString("Instrument '%1' on '%2'\nTip %3 mm\nAxis %4")
                       .arg(QString::fromStdString(ins->name), QString::fromStdString(ins->tool), fmt(ins->tip_mm),
                            QString("(%1, %2, %3)").arg(fmt(ins->axis.x(), 3), fmt(ins->axis.y(), 3), fmt(ins->axis.z(), 3)));
    if (const auto& p = case_->pivot()) {
        text += QString("\nPivot RMS %1 mm, %2 samples (%3 rejected), spread %4°")
                    .arg(fmt(p->rms_mm, 3))
                    .arg(p->samples_used)
                    .arg(p->samples_rejected)
                    .arg(fmt(p->rotation_spread.max_deg, 1));
        for (const auto& w : p->warnings) text += "\nwarning: " + QString::fromStdString(w);
    }
    if (const auto& ad = case_->axisDrill()) {
        text += QString("\nBall drills %1 / %2 mm: tips %3 mm apart (mismatch %4)")
                    .arg(fmt(ad->settings.short_length_mm, 1), fmt(ad->settings.long_length_mm, 1),
                         fmt(ad->axis.tip_distance_mm), fmt(ad->axis.length_mismatch_mm, 3));
        text += QString("\nDrill model fit %1 mm (eqs. 21-23)").arg(fmt(ad->drill.fre_mm, 3));
        for (const auto& w : ad->axis.warnings) text += "\nwarning: " + QString::fromStdString(w);
    }
    pages_->calibration->setText(text);
}

const ToolDefinition* MainWindow::instrumentTool() const {
    for (const auto& t : tracking_->site().tools) {
        if (t.name == tracking_->instrumentTool()) return &t;
    }
    return nullptr;
}

double MainWindow::mountedLength() const {
    return pages_->mounted_length->value() > 0 ? pages_->mounted_length->value() : pages_->long_length->value();
}

void MainWindow::showVerification() {
    const auto& v = case_->verification();
    if (!v) {
        view3d_->setDrilledPath(std::nullopt);
        return;
    }
    view3d_->setDrilledPath(std::make_pair(v->actual_entry_mm, v->actual_apex_mm), case_->drilledPath());
    // From the side of the planned axis, entry up: the hole and the plan side by side.
    const Eigen::Vector3d axis = (case_->plan()->apex_mm - case_->plan()->entry_mm).normalized();
    view3d_->focusOn(0.5 * (v->actual_entry_mm + v->actual_apex_mm), 35.0, axis);
}

void MainWindow::onRegistrationChanged() {
    if (!case_->image()) return;
    const auto& reg = case_->registration();
    auto& T = *pages_->fiducials;
    std::vector<bool> touched;
    for (int i = 0; i < T.rowCount(); ++i) {
        const bool t = static_cast<std::size_t>(i) < reg.touched_mm.size() && reg.touched_mm[static_cast<std::size_t>(i)];
        touched.push_back(t);
        T.setItem(i, 1, new QTableWidgetItem(t ? "yes" : "—"));
        const double fre = static_cast<std::size_t>(i) < reg.fre_mm.size() ? reg.fre_mm[static_cast<std::size_t>(i)] : NAN;
        T.setItem(i, 2, new QTableWidgetItem(std::isnan(fre) ? "—" : fmt(fre, 3)));
    }
    view3d_->setFiducials(case_->image()->fiducials_mm, touched);
    for (std::size_t k : reg.retouch) {
        if (static_cast<int>(k) < T.rowCount()) T.setItem(static_cast<int>(k), 1, new QTableWidgetItem("re-touch"));
    }
    if (!reg.retouch.empty() && !collecting_) T.selectRow(static_cast<int>(reg.retouch.front()));
    pages_->verification->setText(reg.checks.empty() ? "" : pages_->verification->text());
    if (reg.checks.empty()) pages_->verification->setStyleSheet("");
    if (reg.result) {
        QString text = QString("FRE RMS %1 mm over %2 of %3 fiducials (limit %4 mm); predicted TRE at the apex %5 mm")
                           .arg(fmt(reg.result->fre_rms_mm, 3))
                           .arg(reg.result->points_used)
                           .arg(reg.result->fre_mm.size())
                           .arg(fmt(case_->registrationLimits().max_fre_mm, 2))
                           .arg(fmt(reg.predicted_tre_mm, 3));
        for (const auto& w : reg.result->warnings) text += "\nwarning: " + QString::fromStdString(w);
        pages_->registration->setText(text);
        pages_->registration->setStyleSheet("");
        status_->setRegistration(reg.result->fre_rms_mm, reg.predicted_tre_mm);
        // The reference template's markers, now in the image frame.
        std::vector<Eigen::Vector3d> markers;
        for (const auto& t : tracking_->site().tools) {
            if (t.name != tracking_->referenceTool()) continue;
            for (const auto& m : t.markers) markers.push_back(reg.result->moving_to_fixed.matrix() * m);
        }
        view3d_->setReference(markers);
    } else if (!reg.refusal.empty()) {
        pages_->registration->setText("Registration refused: " + QString::fromStdString(reg.refusal));
        pages_->registration->setStyleSheet(kAlarmStyle);
        status_->setRegistration(std::nullopt, std::nullopt);
    } else {
        pages_->registration->setText("Collect at least 3 fiducials");
        pages_->registration->setStyleSheet("");
        status_->setRegistration(std::nullopt, std::nullopt);
        view3d_->setReference({});
    }
}

void MainWindow::startNavigation() {
    auto nav = case_->makeNavigator(tracking_->instrumentTool(), tracking_->referenceTool(), tracking_->staleAfterMs(),
                                    &tracking_->session().events());
    if (!nav) {
        say("Navigation needs the plan, the instrument and the registration", true);
        return;
    }
    tracking_->clearDrilledPath();
    view3d_->setDrilledPath(std::nullopt);
    // Every navigated frame goes to the case's session log, which `trident replay` reproduces.
    const auto log = navigation_engine::newSessionLogPath(case_->folder());
    try {
        tracking_->setNavigator(std::move(nav), log);
    } catch (const std::exception& e) {
        say(QString::fromStdString(std::string("Navigation not started: ") + e.what()), true);
        return;
    }
    say(QString::fromStdString("Navigating; session log " + log.string()));
}

void MainWindow::finishNavigation() {
    if (!tracking_->navigating()) {
        say("Start navigation first", true);
        return;
    }
    const auto path = tracking_->drilledPath();
    tracking_->setNavigator(nullptr);
    try {
        case_->completeNavigation(path, tracking_->sessionLog());
        stepDone(Step::NAVIGATE);
    } catch (const std::exception& e) {
        say(e.what(), true);
    }
}

void MainWindow::updateLiveTouch(const TrackingSnapshot& snap) {
    std::optional<igt::TouchUpdate> taken;
    try {
        taken = live_touches_->update(snap, case_->instrument()->tip_mm);
    } catch (const std::exception& e) {  // a pose in another frame, a clock going back
        pages_->touch->setText(QString("Touch detection: %1").arg(e.what()));
        live_touches_->reset();
        return;
    }
    if (const auto now = live_touches_->current()) {
        pages_->touch->setText(QString("Tip at rest: %1 s, RMS %2 mm (tolerance %3 mm)")
                                   .arg(fmt(now->end_s - now->begin_s, 1), fmt(now->rms_mm, 2),
                                        fmt(live_touches_->toleranceMm(), 2)));
    } else if (!taken) {
        pages_->touch->setText(QString("Tip moving (a touch: at rest within %1 mm for 0.5 s)")
                                   .arg(fmt(live_touches_->toleranceMm(), 2)));
    }
    if (!taken) return;
    const auto& t = taken->taken;
    pages_->touch->setText(QString("Touch taken: %1 frames, RMS %2 mm").arg(t.frames).arg(fmt(t.rms_mm, 2)));
    const int row = pages_->fiducials->currentRow();
    // Only a touch begun after the fiducial was selected (or collecting on touch was switched on) is its touch.
    if (!pages_->auto_collect->isChecked() || collecting_ || verifying_ || row < 0 || t.begin_s < touch_armed_after_s_) {
        return;
    }
    try {
        case_->setTouchedPoint(static_cast<std::size_t>(row), t.point);
        onRegistrationChanged();
        say(QString("Fiducial %1 collected from a touch (%2 frames)").arg(row + 1).arg(t.frames));
        if (row + 1 < pages_->fiducials->rowCount()) pages_->fiducials->selectRow(row + 1);
    } catch (const std::exception& e) {
        say(QString("Fiducial %1 not collected: %2").arg(row + 1).arg(e.what()), true);
    }
}

double MainWindow::displayFps() const {
    const qint64 now = clock_.elapsed();
    int n = 0;
    for (auto t : render_times_) n += (now - t) <= 1000;
    return n;
}

double MainWindow::screenLatencyMs() const {
    const qint64 now = clock_.elapsed();
    double sum = 0.0;
    int n = 0;
    for (const auto& [t, ms] : screen_latency_) {
        if (now - t > 1000) continue;  // nothing live drawn lately (e.g. the tracker is down): no figure
        sum += ms;
        ++n;
    }
    return n > 0 ? sum / n : -1.0;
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
    // The alarm sound: while navigating, with an alarm of the navigation engine or the tracker down.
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
    const RegistrationResult* reg =
        case_ && case_->registration().result ? &*case_->registration().result : nullptr;
    // The drill in the image frame: only from fresh, usable poses of both tools.
    std::optional<DrillPose> drill;
    const auto* hp = snap.tool(tracking_->instrumentTool());
    const auto* ref = snap.tool(tracking_->referenceTool());
    const bool nav_invalid = snap.navigation && snap.navigation->state == navigation::GuidanceState::INVALID;
    // (Not in the verify step: the drilled hole is what is looked at there.)
    if (case_ && reg && case_->instrument() && hp && ref && hp->pose && ref->pose && snap.running && !nav_invalid &&
        current_ != Step::VERIFY) {
        // The navigator's chain, each transform with its frames (the registration reference -> image, the poses
        // "<tool>" -> "tracker", the instrument's tip in its tool's frame): one that does not close shows no drill.
        try {
            const auto& instrument = *case_->instrument();
            const RigidTransform instrument_to_image = navigation::instrumentToImage(
                reg->moving_to_fixed, *ref->pose, *hp->pose, tracking_->referenceTool());
            navigation::instrumentTip(instrument_to_image, instrument);  // the tip is in the posed tool's frame
            DrillPose d;
            d.instrument_to_image = instrument_to_image.matrix();  // the view's (VTK) matrix
            d.tip_mm = instrument.tip_mm;
            d.axis = instrument.axis;
            d.degraded = hp->status != ToolStatus::OK || ref->status != ToolStatus::OK;
            drill = d;
        } catch (const FrameMismatchError& e) {
            const QString why = QString::fromStdString(std::string("Drill not shown, frame mismatch: ") + e.what());
            if (last_message_ != why) say(why, true);
        }
    }
    view3d_->setDrill(drill);
    if (drill && (current_ == Step::NAVIGATE || current_ == Step::REGISTER)) {
        const Eigen::Vector3d tip = drill->instrument_to_image * drill->tip_mm;
        const Eigen::Vector3d axis = (drill->instrument_to_image.linear() * drill->axis).normalized();
        // The slices and the panoramic follow the tip at most at half the display rate, and only when the tip
        // moved by more than a slice pixel (0.17 mm) or the axis by 0.5 deg: reslicing three planes and
        // repainting them costs more than the 3D render.
        const bool moved = !slice_tip_ || (tip - slice_tip_->first).norm() > 0.2 ||
                           axis.dot(slice_tip_->second) < std::cos(0.5 * 3.14159265358979 / 180.0);
        if (status_tick_ % 2 == 0 && moved) {
            slice_tip_ = std::make_pair(tip, axis);
            for (auto* s : slices_) {
                if (current_ == Step::NAVIGATE) s->setCenter(tip);
                s->setTip(std::make_pair(tip, axis));
            }
            panoramic_->setTip(tip);
        }
    } else {
        slice_tip_.reset();
        for (auto* s : slices_) s->setTip(std::nullopt);
        panoramic_->setTip(std::nullopt);
    }
    std::optional<navigation::PlannedAxis> planned;
    if (case_ && case_->plan()) planned = navigation::PlannedAxis{case_->plan()->entry_mm, case_->plan()->apex_mm};
    target_->setGuidance(snap.navigation, planned ? &*planned : nullptr);
    if (view3d_->renderIfChanged()) {
        // The pose of this snapshot's frame is drawn; its latency is taken when the render is on screen.
        if (drill && snap.frame_time != SteadyClock::time_point{}) {
            drawn_frame_ = std::make_pair(snap.frame_time, snap.latency_ms);
        } else {
            drawn_frame_.reset();
        }
    }
    // Slow-changing panels at ~6 Hz.
    if (++status_tick_ % 10 == 0) {
        status_->update(snap, displayFps(), screenLatencyMs());
        if (const auto e = alarm_sound_->error(); !e.empty() && e != sound_error_said_) {
            sound_error_said_ = e;
            say(QString::fromStdString("Alarm sound not available: " + e + " (alarms are shown, but silent)"), true);
        }
        const auto events = tracking_->eventsSince(event_seq_);
        if (!events.empty()) event_seq_ = events.back().seq;
        status_->addEvents(events);
        if (current_ == Step::NAVIGATE) {
            pages_->path->setText(QString("Drilled path: %1 points%2")
                                      .arg(tracking_->drilledPath().size())
                                      .arg(tracking_->navigating() ? "  (navigating)" : ""));
        }
    }
    if (pivot_recording_) {
        const auto rec = tracking_->recording();
        const auto p = CaseModel::pivotProgress(rec.instrument_poses);
        pages_->pivot_progress->setValue(static_cast<int>(std::lround(100.0 * p.fraction)));
        pages_->pivot_label->setText(QString("%1 / %2 poses, rotation %3° / %4° (second axis %5°)%6")
                                         .arg(p.samples)
                                         .arg(p.samples_needed)
                                         .arg(fmt(p.spread_deg, 1))
                                         .arg(fmt(p.spread_needed_deg, 0))
                                         .arg(fmt(p.second_axis_deg, 1))
                                         .arg(p.ready ? "  — ready, stop to calibrate" : ""));
    }
    if (collecting_) {
        const auto rec = tracking_->recording();
        if (collected(rec)) {
            const std::size_t k = *collecting_;
            collecting_.reset();
            const auto done = tracking_->stopRecording();
            try {
                case_->touchFiducial(k, done.instrument_in_reference);
                onRegistrationChanged();
                say(QString("Fiducial %1 collected (%2 frames)").arg(k + 1).arg(done.instrument_in_reference.size()));
                if (static_cast<int>(k) + 1 < pages_->fiducials->rowCount()) pages_->fiducials->selectRow(static_cast<int>(k) + 1);
            } catch (const std::exception& e) {
                say(QString("Fiducial %1 not collected: %2").arg(k + 1).arg(e.what()), true);
            }
        }
    }
    if (current_ == Step::REGISTER && case_ && case_->instrument()) updateLiveTouch(snap);
    if (verifying_) {
        const auto rec = tracking_->recording();
        if (collected(rec)) {
            const Eigen::Vector3d at = *verifying_;
            verifying_.reset();
            try {
                const auto& c = case_->verifyLandmark(at, tracking_->stopRecording().instrument_in_reference);
                const QString text = QString("Landmark (%1, %2, %3): %4 mm from where the registration puts it (limit %5 mm)")
                                         .arg(fmt(at.x(), 1), fmt(at.y(), 1), fmt(at.z(), 1), fmt(c.distance_mm, 2),
                                              fmt(c.limit_mm, 2));
                spdlog::log(c.alarm ? spdlog::level::err : spdlog::level::info, "registration verification: {}", text.toStdString());
                pages_->verification->setText(c.alarm ? "ALARM — " + text + ": do not navigate; re-touch the fiducials" : text);
                pages_->verification->setStyleSheet(c.alarm ? kAlarmStyle : "");
                say(c.alarm ? "Registration verification failed: " + text : "Registration verified: " + text, c.alarm);
            } catch (const std::exception& e) {
                say(QString("Landmark not verified: %1").arg(e.what()), true);
            }
        }
    }
}

bool MainWindow::saveScreenshot(const std::filesystem::path& file) {
    refresh();
    status_->update(tracking_->snapshot(), displayFps(), screenLatencyMs());
    status_->addEvents(tracking_->eventsSince(event_seq_));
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
            onImageLoaded();
            case_->completeLoadImage();
        }
        if (!case_->plan()) {
            const auto s = case_->suggestedPlan("GBL-3.3x8");
            if (!s) throw std::runtime_error("no phantom truth beside the CBCT");
            case_->setPlan("GBL-3.3x8", s->first, s->second);
            onPlanChanged();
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
            onInstrumentChanged();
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
            onRegistrationChanged();
            case_->completeRegistration();
        }
        refreshSteps();
        showStep(Step::NAVIGATE);
        startNavigation();
        return true;
    } catch (const std::exception& e) {
        *error = e.what();
        return false;
    }
}

}  // namespace trident::gui
