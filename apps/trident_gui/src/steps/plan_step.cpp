#include "steps/plan_step.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QRadioButton>
#include <QVBoxLayout>

#include "steps/step_widgets.hpp"
#include "trident/planning/plan.hpp"
#include "views.hpp"

namespace trident::gui {

PlanStep::PlanStep(StepContext& context, QWidget* parent) : StepWidget(navigation::Step::PLAN, context, parent) {
    auto* v = new QVBoxLayout(this);
    auto* form = new QFormLayout;
    implant_ = new QComboBox(this);
    implant_->setObjectName("implantCombo");
    form->addRow("Implant", implant_);
    auto* entry_row = new QHBoxLayout;
    auto* apex_row = new QHBoxLayout;
    const char* en[] = {"entryX", "entryY", "entryZ"};
    const char* an[] = {"apexX", "apexY", "apexZ"};
    for (std::size_t i = 0; i < 3; ++i) {
        entry_[i] = coordinate(en[i], this);
        apex_[i] = coordinate(an[i], this);
        entry_row->addWidget(entry_[i]);
        apex_row->addWidget(apex_[i]);
    }
    form->addRow("Entry (mm)", entry_row);
    form->addRow("Apex (mm)", apex_row);
    v->addLayout(form);
    auto* click_row = new QHBoxLayout;
    click_row->addWidget(new QLabel("Click in a slice sets:", this));
    auto* click_entry = new QRadioButton("entry", this);
    click_entry->setObjectName("clickEntry");
    click_apex_ = new QRadioButton("apex", this);
    click_apex_->setObjectName("clickApex");
    click_entry->setChecked(true);
    click_row->addWidget(click_entry);
    click_row->addWidget(click_apex_);
    v->addLayout(click_row);
    auto* buttons = new QHBoxLayout;
    auto* suggest_button = button("Phantom site 46", "suggestButton", this);
    auto* check_button = button("Check plan", "checkPlanButton", this);
    buttons->addWidget(suggest_button);
    buttons->addWidget(check_button);
    v->addLayout(buttons);
    v->addWidget(new QLabel("Safety findings:", this));
    findings_ = new QListWidget(this);
    findings_->setObjectName("findingsList");
    findings_->setWordWrap(true);
    v->addWidget(findings_, 1);
    auto* accept = button("Accept plan", "acceptPlanButton", this);
    v->addWidget(accept);
    connect(click_apex_, &QRadioButton::toggled, this, [this](bool on) { click_sets_apex_ = on; });
    connect(suggest_button, &QPushButton::clicked, this, [this] { suggest(); });
    connect(check_button, &QPushButton::clicked, this, [this] { check(); });
    connect(accept, &QPushButton::clicked, this, [this] { complete([this] { context_.caseModel().completePlan(); }); });
}

void PlanStep::suggest() {
    const auto s = context_.caseModel().suggestedPlan(implant_->currentText().toStdString());
    if (!s) {
        context_.say("No phantom truth beside this CBCT: place entry and apex by clicking in the slices", true);
        return;
    }
    for (std::size_t i = 0; i < 3; ++i) {
        entry_[i]->setValue(s->first(static_cast<int>(i)));
        apex_[i]->setValue(s->second(static_cast<int>(i)));
    }
    check();
}

void PlanStep::check() {
    Eigen::Vector3d e, a;
    for (std::size_t i = 0; i < 3; ++i) {
        e(static_cast<int>(i)) = entry_[i]->value();
        a(static_cast<int>(i)) = apex_[i]->value();
    }
    auto& model = context_.caseModel();
    try {
        model.setPlan(implant_->currentText().toStdString(), e, a);
        context_.caseChanged(CaseChange::PLAN);
        context_.say(QString("Plan checked: %1").arg(QString::fromStdString(planning::worstSeverity(*model.plan()))));
    } catch (const std::exception& ex) {
        context_.say(QString("Plan refused: %1").arg(ex.what()), true);
    }
}

void PlanStep::caseChanged(CaseChange what) {
    const auto& model = context_.caseModel();
    if (what == CaseChange::IMAGE) {
        implant_->clear();
        for (const auto& e : model.library()) implant_->addItem(QString::fromStdString(e.spec.id));
        implant_->setCurrentText("GBL-3.3x8");
    }
    if (what != CaseChange::PLAN) return;
    const auto& plan = model.plan();
    findings_->clear();
    if (!plan) return;
    implant_->setCurrentText(QString::fromStdString(plan->implant.id));
    for (std::size_t i = 0; i < 3; ++i) {
        entry_[i]->setValue(plan->entry_mm(static_cast<int>(i)));
        apex_[i]->setValue(plan->apex_mm(static_cast<int>(i)));
    }
    for (const auto& f : plan->findings) {
        auto* item = new QListWidgetItem(QString("%1 [%2] %3")
                                             .arg(QString::fromStdString(f.severity).toUpper(),
                                                  QString::fromStdString(f.name), QString::fromStdString(f.message)));
        if (f.severity == "error") item->setForeground(QColor(230, 60, 60));
        if (f.severity == "warning") item->setForeground(QColor(230, 160, 30));
        findings_->addItem(item);
    }
}

void PlanStep::shown() {
    if (const auto& plan = context_.caseModel().plan()) {
        for (auto* s : context_.views().slices) s->setCenter(plan->entry_mm);
    }
}

bool PlanStep::sliceClicked(const Eigen::Vector3d& p_mm) {
    auto& boxes = click_sets_apex_ ? apex_ : entry_;
    for (std::size_t k = 0; k < 3; ++k) boxes[k]->setValue(p_mm(static_cast<int>(k)));
    context_.say(QString("%1 set to %2").arg(click_sets_apex_ ? "Apex" : "Entry", fmt(p_mm)));
    if (!click_sets_apex_) click_apex_->setChecked(true);
    return true;
}

}  // namespace trident::gui
