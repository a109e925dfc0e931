#pragma once
// A workflow step's page (CustusX, MITK: one widget per step): it owns its controls and its state, and
// reaches the rest of the app only through its StepContext. The window shows one page at a time, tells
// every page when the case changed, and refreshes every page on its timer.
#include <Eigen/Core>
#include <QString>
#include <QWidget>
#include <array>
#include <functional>

#include "trident/gui/case_model.hpp"
#include "trident/gui/tracking_service.hpp"
#include "trident/navigation/workflow.hpp"

namespace trident::gui {

class View3D;
class SliceView;
class PanoramicView;
class TargetView;
class StatusPanel;

// The views beside the workflow panel, shared by every step.
struct SharedViews {
    View3D* view3d = nullptr;
    std::array<SliceView*, 3> slices{};  // axial, coronal, sagittal
    TargetView* target = nullptr;
    PanoramicView* panoramic = nullptr;
    StatusPanel* status = nullptr;
};

// What of the case a step changed: the window shows it in the views and in every step's page.
enum class CaseChange { IMAGE, PLAN, INSTRUMENT, REGISTRATION, VERIFICATION };

// What the window gives each step.
class StepContext {
public:
    // The case being worked on; there is none when its folder could not be opened (only the first page shows).
    virtual CaseModel& caseModel() = 0;
    virtual TrackingService& tracking() = 0;
    virtual const SharedViews& views() const = 0;
    // A message for the user in the workflow panel (errors in red).
    virtual void say(const QString& text, bool error = false) = 0;
    virtual void caseChanged(CaseChange what) = 0;
    // The step is complete in the case: the window moves on to the next step.
    virtual void stepDone(navigation::Step step) = 0;

protected:
    ~StepContext() = default;
};

class StepWidget : public QWidget {
public:
    StepWidget(navigation::Step step, StepContext& context, QWidget* parent = nullptr);
    navigation::Step step() const { return step_; }

    // The case changed (through this step or another).
    virtual void caseChanged(CaseChange) {}
    // The page was brought to the front.
    virtual void shown() {}
    // A click in a slice while the page is in front, at `p_mm` (image frame); false: the slices recentre on it.
    virtual bool sliceClicked(const Eigen::Vector3d&) { return false; }
    // Every timer tick, whether the page is in front or not (a recording goes on behind another page).
    virtual void refresh(const TrackingSnapshot&, bool /*in_front*/) {}
    // The slow panels' tick (~6 Hz), for the page in front only.
    virtual void refreshSlow() {}

protected:
    // Completes the step in the case through `complete_in_case` and tells the window; a refusal is said.
    void complete(const std::function<void()>& complete_in_case);

    StepContext& context_;

private:
    navigation::Step step_;
};

}  // namespace trident::gui
