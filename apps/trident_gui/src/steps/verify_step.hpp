#pragma once
// 6. Verify: the deviation report from the plan of the navigated drill path, or of the implant found in a
// post-operative CBCT (the site's post-op evaluator, with its fused pictures); accept.
#include "steps/step.hpp"

class QLabel;
class QLineEdit;
class QTableWidget;

namespace trident::gui {

class VerifyStep : public StepWidget {
public:
    VerifyStep(StepContext& context, QWidget* parent = nullptr);

private:
    void computeReport();
    void evaluatePostop();
    void showReport();

    QLineEdit* postop_folder_ = nullptr;
    QTableWidget* report_ = nullptr;
    QLabel* figure_ = nullptr;  // the evaluator's first picture
};

}  // namespace trident::gui
