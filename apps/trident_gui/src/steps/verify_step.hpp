#pragma once
// 6. Verify: the deviation report of the navigated drill path from the plan; accept.
#include "steps/step.hpp"

class QTableWidget;

namespace trident::gui {

class VerifyStep : public StepWidget {
public:
    VerifyStep(StepContext& context, QWidget* parent = nullptr);

private:
    void computeReport();

    QTableWidget* report_ = nullptr;
};

}  // namespace trident::gui
