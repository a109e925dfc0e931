#pragma once
// 5. Navigate: the navigator on the tracking thread (every frame in the case's session log), the drilled
// path collected until drilling is finished.
#include "steps/step.hpp"

class QLabel;

namespace trident::gui {

class NavigateStep : public StepWidget {
public:
    NavigateStep(StepContext& context, QWidget* parent = nullptr);
    // Starts the navigator; needs the plan, the instrument and the registration.
    void start();
    // The drilled path's length, while in front.
    void refreshSlow() override;

private:
    void finish();

    QLabel* path_ = nullptr;
};

}  // namespace trident::gui
