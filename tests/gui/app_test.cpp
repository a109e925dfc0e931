// The clinical app under Xvfb, driven through its widgets with the QA site: every workflow step is walked
// by clicking, a screenshot is saved after each one (<build>/tests/gui/screenshots), and the checks are on
// what the app shows: the drill model moves on screen when the simulated tool moves, a blocked camera reads
// BLOCKED, the deviation report matches the simulated truth, the case reopens; the axis and drill calibration
// recovers the simulated handpiece's axis and tip; the verify step draws the drilled axis; a tracker that
// disconnects mid-navigation raises the alarm (and its sound) and Reconnect restores tracking.
#include <gtest/gtest.h>

#include <array>

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QTableWidget>
#include <QElapsedTimer>
#include <QTest>
#include <QAction>
#include <algorithm>
#include <QTreeWidget>
#include <fstream>
#include <numbers>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <unistd.h>

#include "../unit/test_files.hpp"
#include "gui_test_support.hpp"
#include "app.hpp"
#include "main_window.hpp"
#include "trident/deviation/deviation.hpp"
#include "trident/instrument_calibration/instrument_file.hpp"
#include "trident/kernel/site_config.hpp"
#include "trident/phantom/phantom.hpp"
#include "trident/virtual_display/virtual_display.hpp"

using namespace trident;
using namespace trident::gui;
namespace fs = std::filesystem;
using navigation::Step;

namespace {

// With TRIDENT_GUI_TEST_XVFB=1 (set by tests/gui/CMakeLists.txt) each test process starts its own Xvfb
// (software OpenGL), stopped at exit; otherwise the current DISPLAY is used.
class OwnXvfb {
public:
    OwnXvfb() {
        const char* want = std::getenv("TRIDENT_GUI_TEST_XVFB");
        if (!want || std::string(want) != "1") return;
        trident::virtual_display::VirtualDisplayOptions options;
        options.force = true;
        display_.emplace(options);
        setenv("DISPLAY", display_->name().c_str(), 1);
        setenv("QT_QPA_PLATFORM", "xcb", 1);
        setenv("LIBGL_ALWAYS_SOFTWARE", "1", 1);
    }

private:
    std::optional<trident::virtual_display::VirtualDisplay> display_;
};

QApplication& app() {
    static OwnXvfb xvfb;
    static int argc = 1;
    static char name[] = "gui_app_test";
    static char* argv[] = {name, nullptr};
    static QApplication* a = [] {
        auto* q = new QApplication(argc, argv);
        applyTheme(*q);
        return q;
    }();
    return *a;
}

fs::path work(const std::string& name, bool clean = true) {
    const fs::path d = fs::path(TRIDENT_BINARY_DIR) / "tests" / "gui" / "work-app" / name;
    if (clean) fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

fs::path shots() {
    const fs::path d(TRIDENT_GUI_SHOTS);
    fs::create_directories(d);
    return d;
}

using test::phantomDir;
using test::qaSite;

template <typename T>
T* child(MainWindow& w, const char* name) {
    T* c = w.findChild<T*>(name);
    if (!c) throw std::runtime_error(std::string("no widget ") + name);
    return c;
}

void click(MainWindow& w, const char* name) {
    auto* b = child<QPushButton>(w, name);
    if (!b->isEnabled()) throw std::runtime_error(std::string(name) + " is disabled");
    QTest::mouseClick(b, Qt::LeftButton);
}

void settle(int ms) { QTest::qWait(ms); }

// Waits (processing events) until `cond` holds or `timeout_ms` passes; whether it holds. (QTest's QTRY_*
// macros report to QTest only: under gtest a timeout would return silently.)
template <typename F>
bool waitFor(F&& cond, int timeout_ms) {
    QElapsedTimer t;
    t.start();
    while (!cond()) {
        if (t.elapsed() > timeout_ms) return cond();
        QTest::qWait(10);
    }
    return true;
}
#define WAIT_TRUE(cond, ms) ASSERT_TRUE(waitFor([&] { return static_cast<bool>(cond); }, ms)) << "timed out: " #cond
#define WAIT_EQ(a, b, ms) \
    ASSERT_TRUE(waitFor([&] { return (a) == (b); }, ms)) << "timed out: " #a " == " #b ", is " << (a).toStdString()

std::unique_ptr<MainWindow> openWindow(const kernel::SiteConfig& site, const fs::path& case_dir) {
    app();
    auto w = std::make_unique<MainWindow>(std::make_unique<TrackingService>(site), case_dir);
    w->resize(1600, 900);
    w->show();
    EXPECT_TRUE(QTest::qWaitForWindowExposed(w.get()));
    settle(200);
    return w;
}

void shot(MainWindow& w, const std::string& name) { EXPECT_TRUE(w.saveScreenshot(shots() / (name + ".png"))); }

// A sound player that records what the app asked of it (no sound card under CI).
class FakePlayer final : public SoundPlayer {
public:
    void start() override {
        playing_ = true;
        ++starts;
    }
    void stop() override {
        playing_ = false;
        ++stops;
    }
    bool playing() const override { return playing_; }
    std::string error() const override { return {}; }
    int starts = 0, stops = 0;

private:
    bool playing_ = false;
};

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

}  // namespace

TEST(GuiApp, AnUnreadableSiteFileExitsWith2BeforeAnyWindow) {
    const std::string cmd = std::string("\"") + TRIDENT_GUI_BIN + "\" /no/such/site.json 2>/dev/null";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 2);
}

TEST(GuiApp, ATrackerPluginThatFailsIsShownInTheAppWithoutACrash) {
    auto site = qaSite();
    site.tracker->plugin = "no_such_tracker";
    auto w = openWindow(site, work("no-tracker-case"));
    EXPECT_TRUE(w->lastMessage().contains("no_such_tracker")) << w->lastMessage().toStdString();
    settle(300);
    EXPECT_TRUE(child<QLabel>(*w, "trackerState")->text().contains("NOT RUNNING"));
    EXPECT_TRUE(w->statusPanel()->alarmText().contains("TRACKER NOT RUNNING"));
    shot(*w, "error_tracker_plugin");
}

TEST(GuiApp, ABadCbctFolderIsAMessageInTheApp) {
    auto w = openWindow(qaSite(), work("bad-cbct-case"));
    child<QLineEdit>(*w, "dicomPath")->setText(QString::fromStdString(work("not-dicom").string()));
    click(*w, "scanButton");
    EXPECT_TRUE(w->lastMessage().contains("Cannot read the CBCT folder")) << w->lastMessage().toStdString();
    EXPECT_TRUE(w->lastMessage().contains("no DICOM image series")) << w->lastMessage().toStdString();
    click(*w, "loadButton");
    EXPECT_TRUE(w->lastMessage().contains("Cannot load the CBCT")) << w->lastMessage().toStdString();
    EXPECT_FALSE(w->caseModel()->image().has_value());
    shot(*w, "error_bad_cbct");
}

TEST(GuiApp, WalkEveryWorkflowStepWithTheSimulatedOperator) {
    const fs::path case_dir = work("case");
    auto site = qaSite();
    auto w = openWindow(site, case_dir);
    ASSERT_NE(w->qa(), nullptr) << "the QA site must give a QA console";
    EXPECT_TRUE(child<QWidget>(*w, "qaConsole")->isVisible());
    auto* model = w->caseModel();

    // 1. Load CBCT: scan, one series, load; fiducials found; accept.
    EXPECT_EQ(w->currentStep(), Step::LOAD_IMAGE);
    child<QLineEdit>(*w, "dicomPath")->setText(QString::fromStdString((phantomDir() / "dicom").string()));
    click(*w, "scanButton");
    EXPECT_EQ(child<QTreeWidget>(*w, "seriesList")->topLevelItemCount(), 1);
    click(*w, "loadButton");
    ASSERT_TRUE(model->image().has_value()) << w->lastMessage().toStdString();
    EXPECT_TRUE(child<QLabel>(*w, "imageSummary")->text().contains("8 ordered")) << child<QLabel>(*w, "imageSummary")->text().toStdString();
    EXPECT_GT(w->view3d()->surfaceTriangles(), 1000u);
    EXPECT_TRUE(w->panoramicView()->hasImage());
    shot(*w, "01_load_image");
    click(*w, "acceptImageButton");
    EXPECT_TRUE(model->workflow().done(Step::LOAD_IMAGE));
    EXPECT_TRUE(fs::exists(case_dir / "load_image.json"));

    // 2. Plan: a click in the axial slice sets the entry to the point under the cursor; then the phantom's
    // 46 site; the planner's safety findings are listed.
    EXPECT_EQ(w->currentStep(), Step::PLAN);
    auto* axial = w->slice(0);
    const QPoint at(axial->width() / 2 + 20, axial->height() / 2 - 10);
    const Eigen::Vector3d expected_entry = axial->toImage(at);
    QTest::mouseClick(axial, Qt::LeftButton, {}, at);
    EXPECT_NEAR(child<QDoubleSpinBox>(*w, "entryX")->value(), expected_entry.x(), 0.01);
    EXPECT_NEAR(child<QDoubleSpinBox>(*w, "entryY")->value(), expected_entry.y(), 0.01);
    EXPECT_NEAR(child<QDoubleSpinBox>(*w, "entryZ")->value(), expected_entry.z(), 0.01);
    click(*w, "suggestButton");
    ASSERT_TRUE(model->plan().has_value()) << w->lastMessage().toStdString();
    auto* findings = child<QListWidget>(*w, "findingsList");
    EXPECT_GE(findings->count(), 3);
    bool nerve = false;
    for (int i = 0; i < findings->count(); ++i) nerve = nerve || findings->item(i)->text().contains("nerve_distance");
    EXPECT_TRUE(nerve);
    shot(*w, "02_plan");
    click(*w, "acceptPlanButton");
    EXPECT_TRUE(model->workflow().done(Step::PLAN));

    // 3. Calibrate: the QA hand pivots in the pit; the progress bar fills; the tip is the tool's true tip.
    EXPECT_EQ(w->currentStep(), Step::CALIBRATE_INSTRUMENT);
    click(*w, "qaPivot");
    settle(100);
    click(*w, "pivotStartButton");
    auto* progress = child<QProgressBar>(*w, "pivotProgress");
    settle(400);
    EXPECT_GT(progress->value(), 0);
    EXPECT_LT(progress->value(), 100);
    shot(*w, "03a_calibrate_progress");
    WAIT_TRUE(progress->value() == 100, 20000);
    click(*w, "pivotStopButton");
    ASSERT_TRUE(model->instrument().has_value()) << w->lastMessage().toStdString();
    EXPECT_LT((model->instrument()->tip_mm - *site.tools[0].tip).norm(), 0.3);
    EXPECT_TRUE(child<QLabel>(*w, "calibrationResult")->text().contains("Pivot RMS"));
    shot(*w, "03_calibrate_instrument");
    // Axis and drill (eqs. 14-23): the QA hand pivots a short (20 mm) and a long (32 mm) ball drill; the
    // surgery drill is 28 mm long, so its tip is eq. 18's. Truth: the simulated handpiece's axis and tip.
    child<QDoubleSpinBox>(*w, "shortLength")->setValue(20.0);
    child<QDoubleSpinBox>(*w, "longLength")->setValue(32.0);
    child<QDoubleSpinBox>(*w, "mountedLength")->setValue(28.0);
    auto* target = child<QComboBox>(*w, "pivotTarget");
    EXPECT_FALSE(child<QPushButton>(*w, "axisDrillButton")->isEnabled());
    const auto recordBallDrill = [&](const char* qa_button, int index) {
        target->setCurrentIndex(index);
        click(*w, qa_button);
        settle(100);
        click(*w, "pivotStartButton");
        settle(300);
        EXPECT_LT(progress->value(), 100);
        WAIT_TRUE(progress->value() == 100, 20000);
        click(*w, "pivotStopButton");
    };
    recordBallDrill("qaPivotShort", 1);
    EXPECT_EQ(target->currentIndex(), 2) << "the long drill comes next";
    recordBallDrill("qaPivotLong", 2);
    ASSERT_TRUE(model->ballDrillPivot(BallDrill::SHORT).has_value()) << w->lastMessage().toStdString();
    ASSERT_TRUE(model->ballDrillPivot(BallDrill::LONG).has_value()) << w->lastMessage().toStdString();
    click(*w, "axisDrillButton");
    ASSERT_TRUE(model->axisDrill().has_value()) << w->lastMessage().toStdString();
    const Eigen::Vector3d true_axis = w->qa()->trueAxis();
    const Eigen::Vector3d true_tip = w->qa()->trueTip();
    // The ball drills' true tips: 8 mm short of and 4 mm beyond the mounted drill's along the axis.
    EXPECT_LT((model->axisDrill()->axis.short_tip_mm - (true_tip - 8.0 * true_axis)).norm(), 0.3);
    EXPECT_LT((model->axisDrill()->axis.long_tip_mm - (true_tip + 4.0 * true_axis)).norm(), 0.3);
    EXPECT_LT(angleDeg(model->instrument()->axis, true_axis), 1.0);
    EXPECT_LT((model->instrument()->tip_mm - true_tip).norm(), 0.3);
    // The drill model (chuck face origin, +z to the tip): its 28 mm point is the true tip, its z the true axis.
    const Eigen::Isometry3d m2t = model->axisDrill()->drill.drill_model_to_tool;
    EXPECT_LT((m2t * Eigen::Vector3d(0, 0, 28.0) - true_tip).norm(), 0.3);
    EXPECT_LT(angleDeg(m2t.linear() * Eigen::Vector3d::UnitZ(), true_axis), 1.0);
    EXPECT_TRUE(child<QLabel>(*w, "calibrationResult")->text().contains("Drill model fit"));
    if (auto* page = w->findChild<QScrollArea*>()) page->ensureWidgetVisible(child<QLabel>(*w, "calibrationResult"));
    shot(*w, "03b_calibrate_axis_drill");
    click(*w, "acceptCalibrationButton");
    EXPECT_TRUE(model->workflow().done(Step::CALIBRATE_INSTRUMENT));
    // The saved instrument file is the axis-and-drill instrument (navigation uses it).
    ASSERT_TRUE(fs::exists(case_dir / "instrument.json"));
    const auto saved = instrument_calibration::loadInstrumentFile(case_dir / "instrument.json");
    EXPECT_LT((saved.tip_mm - model->instrument()->tip_mm).norm(), 1e-6);
    EXPECT_LT(angleDeg(saved.axis, true_axis), 1.0);

    // 4. Register: touch and collect every fiducial; redo one; FRE per fiducial in the table.
    EXPECT_EQ(w->currentStep(), Step::REGISTER);
    auto* table = child<QTableWidget>(*w, "fiducialTable");
    ASSERT_EQ(table->rowCount(), 8);
    const auto collect = [&](int row) {
        table->selectRow(row);
        click(*w, "qaTouch");
        settle(120);
        click(*w, "collectButton");
        WAIT_TRUE(table->item(row, 1) && table->item(row, 1)->text() == "yes", 10000);
    };
    for (int r = 0; r < 8; ++r) collect(r);
    ASSERT_TRUE(model->registration().result.has_value());
    EXPECT_LT(model->registration().result->fre_rms_mm, 0.3);
    // Redo F4: forgotten, then collected again by resting the tip on it (a live touch), the table moving on.
    table->selectRow(3);
    click(*w, "forgetButton");
    EXPECT_EQ(table->item(3, 1)->text().toStdString(), "—");
    click(*w, "qaRest");
    settle(300);
    child<QCheckBox>(*w, "autoCollect")->setChecked(true);
    table->selectRow(3);
    click(*w, "qaTouch");
    settle(1000);  // held 1 s, then lifted: the touch is taken when the tip leaves
    WAIT_TRUE(child<QLabel>(*w, "touchLabel")->text().startsWith("Tip at rest"), 5000);
    click(*w, "qaRest");
    WAIT_TRUE(table->item(3, 1) && table->item(3, 1)->text() == "yes", 10000)
        << child<QLabel>(*w, "touchLabel")->text().toStdString() << " | " << w->lastMessage().toStdString();
    EXPECT_TRUE(w->lastMessage().contains("Fiducial 4 collected from a touch")) << w->lastMessage().toStdString();
    EXPECT_EQ(table->currentRow(), 4);
    child<QCheckBox>(*w, "autoCollect")->setChecked(false);
    for (int r = 0; r < 8; ++r) EXPECT_NE(table->item(r, 2)->text().toStdString(), "—") << r;
    EXPECT_TRUE(child<QLabel>(*w, "registrationQuality")->text().contains("FRE"));
    // The site's trace method: a landmark added to the table, the tip "traced" while it rests on the tube (too
    // few points): refused with the reason; then the QA hand traces four teeth live: registered, at the implant
    // site within the trace method's worst case plus the calibrated tip's error (the pointer keeps one
    // orientation, so that error shifts the whole trace); back to the fiducial method, its fit is back.
    auto* methods = child<QComboBox>(*w, "registrationMethod");
    ASSERT_GE(methods->findText("trace_registration"), 0);
    EXPECT_FALSE(child<QPushButton>(*w, "traceButton")->isEnabled());
    methods->setCurrentText("trace_registration");
    EXPECT_TRUE(child<QPushButton>(*w, "traceButton")->isEnabled());
    EXPECT_FALSE(model->registration().result.has_value()) << "no trace yet";
    for (int i = 0; i < 3; ++i) {
        child<QDoubleSpinBox>(*w, std::array{"landmarkX", "landmarkY", "landmarkZ"}[static_cast<std::size_t>(i)])
            ->setValue(model->plan()->entry_mm(i));
    }
    click(*w, "addLandmarkButton");
    ASSERT_EQ(table->rowCount(), 9);
    EXPECT_EQ(table->verticalHeaderItem(8)->text().toStdString(), "L1");
    click(*w, "traceButton");
    WAIT_TRUE(child<QLabel>(*w, "traceLabel")->text().startsWith("Tracing:"), 5000);
    settle(300);
    click(*w, "traceButton");
    EXPECT_TRUE(child<QLabel>(*w, "traceLabel")->text().startsWith("Trace: ")) << child<QLabel>(*w, "traceLabel")->text().toStdString();
    EXPECT_FALSE(model->registration().trace_mm.empty());
    EXPECT_FALSE(model->registration().result.has_value());
    const QString refused = child<QLabel>(*w, "registrationLabel")->text();
    EXPECT_TRUE(refused.startsWith("Registration refused: the trace has")) << refused.toStdString();
    click(*w, "traceButton");
    click(*w, "qaTrace");
    const double trace_s = 300 * 0.02;  // the QA trace: 75 points on each of four teeth, 20 ms each
    EXPECT_TRUE(w->lastMessage().startsWith("QA: tracing 300 points")) << w->lastMessage().toStdString();
    WAIT_TRUE(w->qa()->playedSeconds().value_or(0.0) > trace_s + 0.1, 60000);
    click(*w, "traceButton");
    ASSERT_TRUE(model->registration().result.has_value()) << model->registration().refusal;
    ASSERT_TRUE(model->registration().result->surface_rms_mm.has_value());
    // Every traced point seen at 60 Hz, less those within 0.2 mm of the one before (merged).
    EXPECT_GT(model->registration().trace_mm.size(), 270u);
    EXPECT_LT(*model->registration().result->surface_rms_mm, 0.15);
    {
        const Eigen::Vector3d site = model->image()->truth->site46_crest_mm;
        const Eigen::Vector3d at_site =
            model->registration().result->moving_to_fixed.applyToPoint(w->qa()->imageToReference() * site);
        const double tip_error = (model->instrument()->tip_mm - true_tip).norm();
        EXPECT_LT((at_site - site).norm(), 0.2 + tip_error) << "tip error " << tip_error;
    }
    EXPECT_TRUE(child<QLabel>(*w, "registrationLabel")->text().startsWith("Surface RMS"))
        << child<QLabel>(*w, "registrationLabel")->text().toStdString();
    methods->setCurrentText("fiducial_registration");
    ASSERT_TRUE(model->registration().result.has_value()) << model->registration().refusal;
    EXPECT_EQ(model->registration().result->points_used, 8);
    EXPECT_FALSE(child<QPushButton>(*w, "traceButton")->isEnabled());
    // Verify at a landmark not used (the planned entry on the crest), touched by the QA hand.
    const Eigen::Vector3d landmark = model->plan()->entry_mm;
    for (int i = 0; i < 3; ++i) {
        child<QDoubleSpinBox>(*w, std::array{"landmarkX", "landmarkY", "landmarkZ"}[static_cast<std::size_t>(i)])
            ->setValue(landmark(i));
    }
    click(*w, "qaTouchLandmark");
    settle(120);
    click(*w, "verifyLandmarkButton");
    WAIT_TRUE(!child<QLabel>(*w, "verificationLabel")->text().isEmpty(), 10000);
    const QString verified = child<QLabel>(*w, "verificationLabel")->text();
    EXPECT_TRUE(verified.contains("mm from where the registration puts it")) << verified.toStdString();
    EXPECT_FALSE(verified.contains("ALARM")) << verified.toStdString();
    ASSERT_EQ(model->registration().checks.size(), 1u);
    EXPECT_LT(model->registration().checks[0].distance_mm, 0.4);
    shot(*w, "04_register");
    click(*w, "acceptRegistrationButton");
    EXPECT_TRUE(model->workflow().done(Step::REGISTER));

    // 5. Navigate: the drill model is shown and moves on screen when the simulated tool moves.
    EXPECT_EQ(w->currentStep(), Step::NAVIGATE);
    click(*w, "navStartButton");
    click(*w, "qaHover");
    WAIT_TRUE(w->view3d()->drillVisible(), 5000);
    settle(300);
    ASSERT_TRUE(w->view3d()->drillTip().has_value());
    const QPointF hover_px = w->view3d()->project(*w->view3d()->drillTip());
    EXPECT_EQ(w->targetView()->stateText().toStdString(), "VALID");
    child<QDoubleSpinBox>(*w, "qaLateral")->setValue(0.8);
    child<QDoubleSpinBox>(*w, "qaAngle")->setValue(3.0);
    click(*w, "qaDrill");
    settle(1200);  // 4.8 mm down at 4 mm/s
    const QPointF drill_px = w->view3d()->project(*w->view3d()->drillTip());
    EXPECT_GT(std::hypot(drill_px.x() - hover_px.x(), drill_px.y() - hover_px.y()), 5.0)
        << "hover " << hover_px.x() << "," << hover_px.y() << " drilling " << drill_px.x() << "," << drill_px.y();
    EXPECT_TRUE(w->targetView()->numbersText().contains("to apex"));
    shot(*w, "05_navigate");
    // A blocked camera: BLOCKED in the status panel, guidance DEGRADED (and said so), then back.
    child<QCheckBox>(*w, "qaBlock_right")->setChecked(true);
    WAIT_EQ(w->statusPanel()->cameraText("right"), QString("BLOCKED"), 5000);
    WAIT_EQ(w->targetView()->stateText(), QString("DEGRADED"), 5000);
    EXPECT_TRUE(w->statusPanel()->alarmText().contains("right")) << w->statusPanel()->alarmText().toStdString();
    shot(*w, "05b_navigate_camera_blocked");
    child<QCheckBox>(*w, "qaBlock_right")->setChecked(false);
    WAIT_EQ(w->statusPanel()->cameraText("right"), QString("OK"), 5000);
    settle(3500);  // the rest of the way down and back up
    click(*w, "navFinishButton");
    EXPECT_TRUE(model->workflow().done(Step::NAVIGATE)) << w->lastMessage().toStdString();

    // 6. Verify: the report from the navigated path matches the simulated drill.
    EXPECT_EQ(w->currentStep(), Step::VERIFY);
    click(*w, "computeReportButton");
    ASSERT_TRUE(model->verification().has_value()) << w->lastMessage().toStdString();
    ASSERT_TRUE(w->qa()->lastDrill().has_value());
    const ImplantPlan plan = *model->plan();  // a copy: the window (and its model) is closed below
    const auto truth = deviation::computeDeviation(plan.entry_mm, plan.apex_mm, w->qa()->lastDrill()->entry_mm,
                                                   w->qa()->lastDrill()->apex_mm);
    const auto& d = model->verification()->deviation;
    EXPECT_NEAR(d.entry_mm, truth.entry_mm, 0.35);
    EXPECT_NEAR(d.exit_mm, truth.exit_mm, 0.45);
    EXPECT_NEAR(d.angle_deg, truth.angle_deg, 0.6);
    auto* report = child<QTableWidget>(*w, "reportTable");
    ASSERT_GE(report->rowCount(), 3);
    EXPECT_EQ(report->item(0, 1)->text().toStdString(), QString::number(d.entry_mm, 'f', 2).toStdString() + " mm");
    // The drilled axis is drawn in 3D from the report's actual entry to its actual exit, over the path points.
    const auto drawn = w->view3d()->drilledAxisActor();
    ASSERT_TRUE(drawn.has_value());
    EXPECT_LT((drawn->first - model->verification()->actual_entry_mm).norm(), 1e-6);
    EXPECT_LT((drawn->second - model->verification()->actual_apex_mm).norm(), 1e-6);
    EXPECT_LT((drawn->first - w->qa()->lastDrill()->entry_mm).norm(), 0.5);
    EXPECT_EQ(w->view3d()->drilledPointsShown(), model->verification()->points);
    const QPointF on_screen = w->view3d()->project(drawn->first);
    EXPECT_TRUE(QRectF(0, 0, w->view3d()->width(), w->view3d()->height()).contains(on_screen));
    shot(*w, "06_verify");
    // The same measured in a post-operative CBCT of the drilled jaw, through the site's post-op evaluator.
    const auto postop = test::writePostopScan(work("postop-scan") / "dicom", w->qa()->lastDrill()->entry_mm,
                                              w->qa()->lastDrill()->apex_mm, plan.implant.diameter_mm);
    child<QLineEdit>(*w, "postopFolder")->setText(QString::fromStdString(postop.string()));
    click(*w, "evaluatePostopButton");
    ASSERT_FALSE(model->verification()->postop_dir.empty()) << w->lastMessage().toStdString();
    EXPECT_NEAR(model->verification()->deviation.entry_mm, truth.entry_mm, 0.15);
    EXPECT_NEAR(model->verification()->deviation.angle_deg, truth.angle_deg, 0.5);
    EXPECT_EQ(report->item(report->rowCount() - 1, 0)->text().toStdString(), "Measured in");
    EXPECT_FALSE(child<QLabel>(*w, "postopFigure")->pixmap(Qt::ReturnByValue).isNull());
    shot(*w, "06b_verify_postop");
    click(*w, "acceptVerifyButton");
    EXPECT_TRUE(model->workflow().done(Step::VERIFY));

    // Reopen the case in a new window: every step done, the plan back in the views; a step can be reopened.
    w.reset();
    auto again = openWindow(site, case_dir);
    for (auto s : navigation::kAllSteps) EXPECT_TRUE(again->caseModel()->workflow().done(s)) << navigation::toString(s);
    ASSERT_TRUE(again->caseModel()->plan().has_value());
    EXPECT_NEAR((again->caseModel()->plan()->entry_mm - plan.entry_mm).norm(), 0.0, 1e-6);
    EXPECT_TRUE(again->view3d()->drilledAxisActor().has_value()) << "the reopened case draws the drilled axis";
    again->showStep(Step::PLAN);
    EXPECT_EQ(again->currentStep(), Step::PLAN);
    shot(*again, "07_reopened_case");
}

TEST(GuiApp, ATrackerDisconnectMidNavigationRaisesTheAlarmAndReconnectRestoresTracking) {
    const auto site = qaSite("qa_gui_sound.json");  // "gui": {"alarm_sound": "tone"}
    ASSERT_EQ(site.gui.alarm_sound.value_or(""), "tone");
    auto w = openWindow(site, work("disconnect-case"));
    ASSERT_NE(w->qa(), nullptr);
    EXPECT_TRUE(w->alarmSound().configured());
    auto fake = std::make_unique<FakePlayer>();
    FakePlayer* player = fake.get();
    w->alarmSound().setPlayer(std::move(fake));
    std::string error;
    ASSERT_TRUE(w->qaPrepareNavigation(phantomDir(), &error)) << error;
    // The hand at rest beside the pit: guidance VALID and no alarm (over the entry, this plan's nerve margin
    // alarm would sound).
    click(*w, "qaRest");
    WAIT_EQ(w->targetView()->stateText(), QString("VALID"), 10000);
    WAIT_TRUE(w->view3d()->drillVisible(), 5000);
    ASSERT_TRUE(waitFor([&] { return !player->playing(); }, 5000)) << w->statusPanel()->alarmText().toStdString();

    // The cable is pulled: the tracker's frames throw.
    child<QCheckBox>(*w, "qaDisconnect")->setChecked(true);
    WAIT_TRUE(!w->tracking().running(), 5000);
    WAIT_TRUE(w->statusPanel()->alarmText().contains("TRACKER NOT RUNNING"), 5000);
    EXPECT_TRUE(w->lastMessage().contains("Tracker lost")) << w->lastMessage().toStdString();
    EXPECT_TRUE(w->lastMessage().contains("cable was pulled")) << w->lastMessage().toStdString();
    EXPECT_TRUE(w->lastMessage().contains("Reconnect tracker")) << w->lastMessage().toStdString();
    EXPECT_TRUE(child<QLabel>(*w, "trackerState")->text().contains("NOT RUNNING"));
    EXPECT_TRUE(player->playing()) << "the alarm sound plays while the tracker is down during navigation";
    EXPECT_EQ(player->starts, 1);
    // Nothing is shown as live, and stays so (no hang: the window keeps refreshing).
    settle(500);
    EXPECT_FALSE(w->view3d()->drillVisible());
    EXPECT_EQ(w->targetView()->stateText().toStdString(), "INVALID");
    EXPECT_EQ(w->targetView()->numbersText().toStdString(), "--");
    const auto snap = w->tracking().snapshot();
    for (const auto& t : snap.tools) EXPECT_FALSE(t.pose.has_value()) << t.name;
    EXPECT_FALSE(w->statusPanel()->toolText("handpiece").contains(": OK")) << w->statusPanel()->toolText("handpiece").toStdString();
    EXPECT_EQ(w->statusPanel()->cameraText("middle").toStdString(), "MISSING");
    shot(*w, "05c_navigate_tracker_lost");

    // Reconnect while the cable is still out: refused again, the alarm stays.
    w->findChild<QAction*>("reconnectAction")->trigger();
    WAIT_TRUE(!w->tracking().running(), 5000);
    WAIT_TRUE(player->playing(), 5000);
    EXPECT_FALSE(w->view3d()->drillVisible());

    // Cable back in, Reconnect: tracking, guidance and the drill model come back; the sound stops.
    child<QCheckBox>(*w, "qaDisconnect")->setChecked(false);
    auto* reconnect = w->findChild<QAction*>("reconnectAction");
    ASSERT_NE(reconnect, nullptr);
    reconnect->trigger();
    WAIT_TRUE(w->tracking().running(), 5000);
    WAIT_EQ(w->targetView()->stateText(), QString("VALID"), 10000);
    WAIT_TRUE(w->view3d()->drillVisible(), 5000);
    WAIT_TRUE(!player->playing(), 5000);
    EXPECT_GE(player->stops, 1);
    WAIT_TRUE(!w->statusPanel()->alarmText().contains("TRACKER NOT RUNNING"), 5000);
    EXPECT_TRUE(child<QLabel>(*w, "trackerState")->text().contains("running"));
}

TEST(GuiApp, AMissingOrBadAlarmSoundIsAMessageNotACrash) {
    auto site = qaSite();
    const fs::path dir = work("sound");
    site.gui.alarm_sound = (dir / "no-such.wav").string();
    {
        auto w = openWindow(site, work("sound-missing-case"));
        EXPECT_TRUE(w->lastMessage().contains("Alarm sound not available")) << w->lastMessage().toStdString();
        EXPECT_TRUE(w->lastMessage().contains("no such file")) << w->lastMessage().toStdString();
        w->alarmSound().setActive(true);  // an alarm with a broken sound: still no crash
        settle(100);
        EXPECT_FALSE(w->alarmSound().playing());
        w->alarmSound().setActive(false);
    }
    {
        std::ofstream(dir / "text.wav") << "this is not a WAV file, just text that is long enough to be read";
        site.gui.alarm_sound = (dir / "text.wav").string();
        auto w = openWindow(site, work("sound-bad-case"));
        EXPECT_TRUE(w->lastMessage().contains("not a WAV file")) << w->lastMessage().toStdString();
    }
    {
        // The generated tone goes through the real player (QSoundEffect): started and stopped with the alarm.
        writeAlarmTone(dir / "tone.wav");
        EXPECT_EQ(checkWavFile(dir / "tone.wav"), "");
        site.gui.alarm_sound = (dir / "tone.wav").string();
        auto w = openWindow(site, work("sound-ok-case"));
        EXPECT_FALSE(w->lastMessage().contains("Alarm sound")) << w->lastMessage().toStdString();
        w->alarmSound().setActive(true);
        EXPECT_TRUE(w->alarmSound().playing());
        settle(200);
        w->alarmSound().setActive(false);
        EXPECT_FALSE(w->alarmSound().playing());
    }
}

// A tracker plugin whose nextFrame does not return for 1.5 s (stalling_fixture): the status panel says
// STALLED with the reason while the window goes on refreshing, and tracking resumes when the call returns.
TEST(GuiApp, ATrackerStuckInNextFrameIsShownStalledAndTheWindowStaysResponsive) {
    auto site = qaSite();
    site.tracker->plugin = "stalling_fixture";
    site.tracker->config.params_json = "{}";
    site.plugin_dirs.push_back(TRIDENT_ENGINE_FIXTURE_DIR);
    auto w = openWindow(site, work("stalled-case"));
    WAIT_TRUE(w->statusPanel()->alarmText().contains("TRACKER STALLED"), 5000);
    EXPECT_TRUE(child<QLabel>(*w, "trackerState")->text().contains("STALLED"));
    EXPECT_TRUE(child<QLabel>(*w, "trackerState")->text().contains("no answer from the tracking loop"));
    const int frames_before = w->displayFrames();
    settle(300);  // the event loop runs while the tracker's call is stuck
    EXPECT_GE(w->displayFrames(), frames_before);
    WAIT_TRUE(!w->statusPanel()->alarmText().contains("TRACKER STALLED"), 5000);
    EXPECT_TRUE(child<QLabel>(*w, "trackerState")->text().contains("running"));
}
