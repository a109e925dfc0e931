#include "steps/verify_step.hpp"

#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPixmap>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <utility>
#include <vector>

#include "steps/step_widgets.hpp"

namespace trident::gui {

VerifyStep::VerifyStep(StepContext& context, QWidget* parent) : StepWidget(navigation::Step::VERIFY, context, parent) {
    auto* v = new QVBoxLayout(this);
    auto* compute = button("Compute deviation report (navigated path)", "computeReportButton", this);
    v->addWidget(compute);
    auto* postop_row = new QHBoxLayout;
    postop_folder_ = new QLineEdit(this);
    postop_folder_->setObjectName("postopFolder");
    postop_folder_->setPlaceholderText("post-operative CBCT (DICOM folder)");
    postop_row->addWidget(postop_folder_, 1);
    auto* postop = button("Evaluate post-op CBCT", "evaluatePostopButton", this);
    postop_row->addWidget(postop);
    v->addLayout(postop_row);
    report_ = new QTableWidget(0, 2, this);
    report_->setObjectName("reportTable");
    report_->setHorizontalHeaderLabels({"Deviation", "Value"});
    report_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
    report_->horizontalHeader()->setStretchLastSection(true);
    report_->verticalHeader()->setVisible(false);
    report_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    v->addWidget(report_, 1);
    figure_ = new QLabel(this);
    figure_->setObjectName("postopFigure");
    figure_->setAlignment(Qt::AlignCenter);
    v->addWidget(figure_);
    auto* accept = button("Accept report", "acceptVerifyButton", this);
    v->addWidget(accept);
    connect(compute, &QPushButton::clicked, this, [this] { computeReport(); });
    connect(postop, &QPushButton::clicked, this, [this] { evaluatePostop(); });
    connect(accept, &QPushButton::clicked, this,
            [this] { complete([this] { context_.caseModel().completeVerify(); }); });
}

void VerifyStep::computeReport() {
    try {
        context_.caseModel().verify();
        showReport();
        context_.say("Deviation report computed from the navigated drill path");
    } catch (const std::exception& e) {
        context_.say(e.what(), true);
    }
}

void VerifyStep::evaluatePostop() {
    const auto dir = postop_folder_->text().trimmed().toStdString();
    if (dir.empty()) {
        context_.say("Enter the post-operative CBCT's DICOM folder", true);
        return;
    }
    context_.say("Evaluating the post-operative CBCT…");
    try {
        context_.caseModel().verifyFromPostop(dir);
        showReport();
        context_.say("Deviation report measured in the post-operative CBCT");
    } catch (const std::exception& e) {
        context_.say(e.what(), true);
    }
}

void VerifyStep::showReport() {
    const auto& r = *context_.caseModel().verification();
    std::vector<std::pair<QString, QString>> rows = {
        {"Entry deviation", fmt(r.deviation.entry_mm) + " mm"},
        {"Exit (apex) deviation", fmt(r.deviation.exit_mm) + " mm"},
        {"Angle deviation", fmt(r.deviation.angle_deg) + "°"},
        {"Depth (+ deeper)", fmt(r.deviation.depth_mm) + " mm"},
        {"Lateral at entry", fmt(r.deviation.lateral_entry_mm) + " mm"},
        {"Lateral at apex", fmt(r.deviation.lateral_exit_mm) + " mm"}};
    if (r.postop_dir.empty()) {
        rows.push_back({"Path points / line RMS", QString("%1 / %2 mm").arg(r.points).arg(fmt(r.line_rms_mm))});
    } else {
        rows.push_back({"Measured in", QString::fromStdString(r.postop_dir.string())});
    }
    report_->setRowCount(static_cast<int>(rows.size()));
    for (int i = 0; i < static_cast<int>(rows.size()); ++i) {
        report_->setItem(i, 0, new QTableWidgetItem(rows[static_cast<std::size_t>(i)].first));
        report_->setItem(i, 1, new QTableWidgetItem(rows[static_cast<std::size_t>(i)].second));
    }
    figure_->clear();
    if (!r.figures.empty()) {
        const QPixmap picture(QString::fromStdString(r.figures.front().string()));
        // Small enough to leave the table its rows.
        if (!picture.isNull()) figure_->setPixmap(picture.scaled(340, 150, Qt::KeepAspectRatio, Qt::SmoothTransformation));
    }
    context_.caseChanged(CaseChange::VERIFICATION);
}

}  // namespace trident::gui
