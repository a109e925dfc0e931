#include "steps/verify_step.hpp"

#include <QHeaderView>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <utility>
#include <vector>

#include "steps/step_widgets.hpp"

namespace trident::gui {

VerifyStep::VerifyStep(StepContext& context, QWidget* parent) : StepWidget(navigation::Step::VERIFY, context, parent) {
    auto* v = new QVBoxLayout(this);
    auto* compute = button("Compute deviation report", "computeReportButton", this);
    v->addWidget(compute);
    report_ = new QTableWidget(0, 2, this);
    report_->setObjectName("reportTable");
    report_->setHorizontalHeaderLabels({"Deviation", "Value"});
    report_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
    report_->horizontalHeader()->setStretchLastSection(true);
    report_->verticalHeader()->setVisible(false);
    report_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    v->addWidget(report_, 1);
    auto* accept = button("Accept report", "acceptVerifyButton", this);
    v->addWidget(accept);
    connect(compute, &QPushButton::clicked, this, [this] { computeReport(); });
    connect(accept, &QPushButton::clicked, this,
            [this] { complete([this] { context_.caseModel().completeVerify(); }); });
}

void VerifyStep::computeReport() {
    try {
        const auto& r = context_.caseModel().verify();
        const std::vector<std::pair<QString, QString>> rows = {
            {"Entry deviation", fmt(r.deviation.entry_mm) + " mm"},
            {"Exit (apex) deviation", fmt(r.deviation.exit_mm) + " mm"},
            {"Angle deviation", fmt(r.deviation.angle_deg) + "°"},
            {"Depth (+ deeper)", fmt(r.deviation.depth_mm) + " mm"},
            {"Lateral at entry", fmt(r.deviation.lateral_entry_mm) + " mm"},
            {"Lateral at apex", fmt(r.deviation.lateral_exit_mm) + " mm"},
            {"Path points / line RMS", QString("%1 / %2 mm").arg(r.points).arg(fmt(r.line_rms_mm))}};
        report_->setRowCount(static_cast<int>(rows.size()));
        for (int i = 0; i < static_cast<int>(rows.size()); ++i) {
            report_->setItem(i, 0, new QTableWidgetItem(rows[static_cast<std::size_t>(i)].first));
            report_->setItem(i, 1, new QTableWidgetItem(rows[static_cast<std::size_t>(i)].second));
        }
        context_.caseChanged(CaseChange::VERIFICATION);
        context_.say("Deviation report computed from the navigated drill path");
    } catch (const std::exception& e) {
        context_.say(e.what(), true);
    }
}

}  // namespace trident::gui
