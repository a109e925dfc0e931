#pragma once
// 2. Plan implant: an implant from the library, entry and apex typed or clicked in a slice (or the phantom's
// site 46), checked by the planner with its safety findings; accept.
#include <array>

#include "steps/step.hpp"

class QComboBox;
class QDoubleSpinBox;
class QListWidget;
class QRadioButton;

namespace trident::gui {

class PlanStep : public StepWidget {
public:
    PlanStep(StepContext& context, QWidget* parent = nullptr);
    void caseChanged(CaseChange what) override;
    void shown() override;
    // Sets the entry (then the apex is next) or the apex.
    bool sliceClicked(const Eigen::Vector3d& p_mm) override;

private:
    void suggest();
    void check();

    QComboBox* implant_ = nullptr;
    std::array<QDoubleSpinBox*, 3> entry_{}, apex_{};
    QRadioButton* click_apex_ = nullptr;
    QListWidget* findings_ = nullptr;
    bool click_sets_apex_ = false;
};

}  // namespace trident::gui
