#include "steps/navigate_step.hpp"

#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>

#include "steps/step_widgets.hpp"
#include "views.hpp"

namespace trident::gui {

NavigateStep::NavigateStep(StepContext& context, QWidget* parent)
    : StepWidget(navigation::Step::NAVIGATE, context, parent) {
    auto* v = new QVBoxLayout(this);
    auto* start_button = button("Start navigation", "navStartButton", this);
    auto* finish_button = button("Finish drilling", "navFinishButton", this);
    v->addWidget(start_button);
    path_ = new QLabel("Drilled path: 0 points", this);
    path_->setObjectName("pathLabel");
    v->addWidget(path_);
    v->addWidget(finish_button);
    v->addStretch(1);
    connect(start_button, &QPushButton::clicked, this, [this] { start(); });
    connect(finish_button, &QPushButton::clicked, this, [this] { finish(); });
}

void NavigateStep::start() {
    auto& tracking = context_.tracking();
    auto& model = context_.caseModel();
    auto nav = model.makeNavigator(tracking.instrumentTool(), tracking.referenceTool(), tracking.staleAfterMs(),
                                   &tracking.session().events());
    if (!nav) {
        context_.say("Navigation needs the plan, the instrument and the registration", true);
        return;
    }
    tracking.clearDrilledPath();
    context_.views().view3d->setDrilledPath(std::nullopt);
    // Every navigated frame goes to the case's session log, which `trident replay` reproduces.
    const auto log = navigation_engine::newSessionLogPath(model.folder());
    try {
        tracking.setNavigator(std::move(nav), log);
    } catch (const std::exception& e) {
        context_.say(QString::fromStdString(std::string("Navigation not started: ") + e.what()), true);
        return;
    }
    context_.say(QString::fromStdString("Navigating; session log " + log.string()));
}

void NavigateStep::finish() {
    auto& tracking = context_.tracking();
    if (!tracking.navigating()) {
        context_.say("Start navigation first", true);
        return;
    }
    const auto path = tracking.drilledPath();
    tracking.setNavigator(nullptr);
    complete([&] { context_.caseModel().completeNavigation(path, tracking.sessionLog()); });
}

void NavigateStep::refreshSlow() {
    const auto& tracking = context_.tracking();
    path_->setText(QString("Drilled path: %1 points%2")
                       .arg(tracking.drilledPath().size())
                       .arg(tracking.navigating() ? "  (navigating)" : ""));
}

}  // namespace trident::gui
