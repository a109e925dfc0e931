#include "steps/step.hpp"

#include <exception>

namespace trident::gui {

StepWidget::StepWidget(navigation::Step step, StepContext& context, QWidget* parent)
    : QWidget(parent), context_(context), step_(step) {}

void StepWidget::complete(const std::function<void()>& complete_in_case) {
    try {
        complete_in_case();
        context_.stepDone(step_);
    } catch (const std::exception& e) {
        context_.say(e.what(), true);
    }
}

}  // namespace trident::gui
