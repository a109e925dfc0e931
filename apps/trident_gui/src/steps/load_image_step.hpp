#pragma once
// 1. Load CBCT: scan a DICOM folder, pick a series, load it (fiducials found), accept.
#include "steps/step.hpp"

class QLabel;
class QLineEdit;
class QListWidget;
class QTreeWidget;

namespace trident::gui {

class LoadImageStep : public StepWidget {
public:
    LoadImageStep(StepContext& context, QWidget* parent = nullptr);
    void caseChanged(CaseChange what) override;

private:
    void scan();
    void load();

    QLineEdit* dicom_path_ = nullptr;
    QTreeWidget* series_ = nullptr;
    QListWidget* warnings_ = nullptr;
    QLabel* image_summary_ = nullptr;
};

}  // namespace trident::gui
