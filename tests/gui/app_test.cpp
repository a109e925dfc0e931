// The clinical app under Xvfb, driven through its widgets with the QA site: every workflow step is walked
// by clicking, a screenshot is saved after each one (<build>/tests/gui/screenshots), and the checks are on
// what the app shows: the drill model moves on screen when the simulated tool moves, a blocked camera reads
// BLOCKED, the deviation report matches the simulated truth, the case reopens.
#include <gtest/gtest.h>

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QProgressBar>
#include <QPushButton>
#include <QTableWidget>
#include <QTest>
#include <QTreeWidget>
#include <cstdlib>
#include <filesystem>
#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

#include "app.hpp"
#include "main_window.hpp"
#include "trident/deviation/deviation.hpp"
#include "trident/kernel/site_config.hpp"
#include "trident/phantom/phantom.hpp"

using namespace trident;
using namespace trident::gui;
namespace fs = std::filesystem;
using navigation::Step;

namespace {

// With TRIDENT_GUI_TEST_XVFB=1 (set by tests/gui/CMakeLists.txt) each test process starts its own Xvfb
// (software OpenGL) and stops it at exit; otherwise the current DISPLAY is used.
class OwnXvfb {
public:
    OwnXvfb() {
        const char* want = std::getenv("TRIDENT_GUI_TEST_XVFB");
        if (!want || std::string(want) != "1") return;
        int fds[2];
        if (pipe(fds) != 0) return;
        pid_ = fork();
        if (pid_ == 0) {
            close(fds[0]);
            const std::string fd = std::to_string(fds[1]);
            execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1920x1080x24", "-nolisten", "tcp",
                   static_cast<char*>(nullptr));
            _exit(127);
        }
        close(fds[1]);
        std::string number;
        char c = 0;
        while (read(fds[0], &c, 1) == 1 && c != '\n') number += c;
        close(fds[0]);
        if (!number.empty()) setenv("DISPLAY", (":" + number).c_str(), 1);
        setenv("QT_QPA_PLATFORM", "xcb", 1);
        setenv("LIBGL_ALWAYS_SOFTWARE", "1", 1);
    }
    ~OwnXvfb() {
        if (pid_ > 0) {
            kill(pid_, SIGTERM);
            waitpid(pid_, nullptr, 0);
        }
    }

private:
    pid_t pid_ = -1;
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

kernel::SiteConfig qaSite() {
    auto site = kernel::loadSiteConfig(fs::path(TRIDENT_SOURCE_DIR) / "resources" / "sites" / "qa_gui.json");
    site.plugin_dirs.push_back(TRIDENT_PLUGIN_DIR);
    return site;
}

fs::path phantomDir() {
    static const fs::path dir = [] {
        const fs::path d = work("phantom");
        phantom::PhantomOptions o;
        o.voxel_mm = 0.4;
        phantom::writePhantom(phantom::generateJawPhantom(o), d);
        return d;
    }();
    return dir;
}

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
    QTRY_VERIFY_WITH_TIMEOUT(progress->value() == 100, 20000);
    click(*w, "pivotStopButton");
    ASSERT_TRUE(model->instrument().has_value()) << w->lastMessage().toStdString();
    const Eigen::Vector3d true_tip = *site.tools[0].tip;
    EXPECT_LT((model->instrument()->tip_mm - true_tip).norm(), 0.3);
    EXPECT_TRUE(child<QLabel>(*w, "calibrationResult")->text().contains("Pivot RMS"));
    shot(*w, "03_calibrate_instrument");
    click(*w, "acceptCalibrationButton");
    EXPECT_TRUE(model->workflow().done(Step::CALIBRATE_INSTRUMENT));

    // 4. Register: touch and collect every fiducial; redo one; FRE per fiducial in the table.
    EXPECT_EQ(w->currentStep(), Step::REGISTER);
    auto* table = child<QTableWidget>(*w, "fiducialTable");
    ASSERT_EQ(table->rowCount(), 8);
    const auto collect = [&](int row) {
        table->selectRow(row);
        click(*w, "qaTouch");
        settle(120);
        click(*w, "collectButton");
        QTRY_VERIFY_WITH_TIMEOUT(table->item(row, 1) && table->item(row, 1)->text() == "yes", 10000);
    };
    for (int r = 0; r < 8; ++r) collect(r);
    ASSERT_TRUE(model->registration().result.has_value());
    EXPECT_LT(model->registration().result->fre_rms_mm, 0.3);
    // Redo F4: forgotten, then collected again.
    table->selectRow(3);
    click(*w, "forgetButton");
    EXPECT_EQ(table->item(3, 1)->text().toStdString(), "—");
    collect(3);
    for (int r = 0; r < 8; ++r) EXPECT_NE(table->item(r, 2)->text().toStdString(), "—") << r;
    EXPECT_TRUE(child<QLabel>(*w, "registrationQuality")->text().contains("FRE"));
    shot(*w, "04_register");
    click(*w, "acceptRegistrationButton");
    EXPECT_TRUE(model->workflow().done(Step::REGISTER));

    // 5. Navigate: the drill model is shown and moves on screen when the simulated tool moves.
    EXPECT_EQ(w->currentStep(), Step::NAVIGATE);
    click(*w, "navStartButton");
    click(*w, "qaHover");
    QTRY_VERIFY_WITH_TIMEOUT(w->view3d()->drillVisible(), 5000);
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
    QTRY_COMPARE_WITH_TIMEOUT(w->statusPanel()->cameraText("right"), QString("BLOCKED"), 5000);
    QTRY_COMPARE_WITH_TIMEOUT(w->targetView()->stateText(), QString("DEGRADED"), 5000);
    EXPECT_TRUE(w->statusPanel()->alarmText().contains("right")) << w->statusPanel()->alarmText().toStdString();
    shot(*w, "05b_navigate_camera_blocked");
    child<QCheckBox>(*w, "qaBlock_right")->setChecked(false);
    QTRY_COMPARE_WITH_TIMEOUT(w->statusPanel()->cameraText("right"), QString("OK"), 5000);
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
    shot(*w, "06_verify");
    click(*w, "acceptVerifyButton");
    EXPECT_TRUE(model->workflow().done(Step::VERIFY));

    // Reopen the case in a new window: every step done, the plan back in the views; a step can be reopened.
    w.reset();
    auto again = openWindow(site, case_dir);
    for (auto s : navigation::kAllSteps) EXPECT_TRUE(again->caseModel()->workflow().done(s)) << navigation::toString(s);
    ASSERT_TRUE(again->caseModel()->plan().has_value());
    EXPECT_NEAR((again->caseModel()->plan()->entry_mm - plan.entry_mm).norm(), 0.0, 1e-6);
    again->showStep(Step::PLAN);
    EXPECT_EQ(again->currentStep(), Step::PLAN);
    shot(*again, "07_reopened_case");
}
