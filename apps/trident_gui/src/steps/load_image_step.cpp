#include "steps/load_image_step.hpp"

#include <QApplication>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QPushButton>
#include <QTreeWidget>
#include <QVBoxLayout>

#include "steps/step_widgets.hpp"

namespace trident::gui {

LoadImageStep::LoadImageStep(StepContext& context, QWidget* parent)
    : StepWidget(navigation::Step::LOAD_IMAGE, context, parent) {
    auto* v = new QVBoxLayout(this);
    auto* row = new QHBoxLayout;
    dicom_path_ = new QLineEdit(this);
    dicom_path_->setObjectName("dicomPath");
    dicom_path_->setPlaceholderText("DICOM folder");
    row->addWidget(dicom_path_, 1);
    auto* browse = button("Browse…", "browseButton", this);
    row->addWidget(browse);
    v->addLayout(row);
    auto* scan_button = button("Scan folder", "scanButton", this);
    v->addWidget(scan_button);
    series_ = new QTreeWidget(this);
    series_->setObjectName("seriesList");
    series_->setHeaderLabels({"Series", "Slices", "Size", "Voxel mm", "Status"});
    series_->setRootIsDecorated(false);
    series_->setMaximumHeight(110);
    v->addWidget(series_);
    auto* load_button = button("Load series", "loadButton", this);
    v->addWidget(load_button);
    image_summary_ = new QLabel(this);
    image_summary_->setObjectName("imageSummary");
    image_summary_->setWordWrap(true);
    v->addWidget(image_summary_);
    v->addWidget(new QLabel("Loader warnings:", this));
    warnings_ = new QListWidget(this);
    warnings_->setObjectName("imageWarnings");
    v->addWidget(warnings_, 1);
    auto* accept = button("Accept image", "acceptImageButton", this);
    v->addWidget(accept);
    connect(browse, &QPushButton::clicked, this, [this] {
        const QString dir = QFileDialog::getExistingDirectory(window(), "DICOM folder", dicom_path_->text());
        if (!dir.isEmpty()) dicom_path_->setText(dir);
    });
    connect(scan_button, &QPushButton::clicked, this, [this] { scan(); });
    connect(load_button, &QPushButton::clicked, this, [this] { load(); });
    connect(accept, &QPushButton::clicked, this,
            [this] { complete([this] { context_.caseModel().completeLoadImage(); }); });
}

void LoadImageStep::scan() {
    series_->clear();
    try {
        const auto result = CaseModel::scanFolder(dicom_path_->text().toStdString());
        for (const auto& s : result.series) {
            auto* item = new QTreeWidgetItem(
                {QString::fromStdString(s.description.empty() ? s.series_uid : s.description), QString::number(s.slices),
                 QString("%1×%2×%3").arg(s.dims.x()).arg(s.dims.y()).arg(s.dims.z()),
                 QString("%1 %2 %3").arg(fmt(s.spacing.x()), fmt(s.spacing.y()), fmt(s.spacing.z())),
                 s.refusal.empty() ? (s.warnings.empty() ? "ok" : QString("%1 warnings").arg(s.warnings.size()))
                                   : "refused: " + QString::fromStdString(s.refusal)});
            item->setData(0, Qt::UserRole, QString::fromStdString(s.series_uid));
            series_->addTopLevelItem(item);
        }
        if (series_->topLevelItemCount() > 0) series_->setCurrentItem(series_->topLevelItem(0));
        context_.say(QString("%1 series found").arg(result.series.size()));
    } catch (const std::exception& e) {
        context_.say(QString("Cannot read the CBCT folder: %1").arg(e.what()), true);
    }
}

void LoadImageStep::load() {
    const QString uid = series_->currentItem() ? series_->currentItem()->data(0, Qt::UserRole).toString() : "";
    try {
        QApplication::setOverrideCursor(Qt::WaitCursor);
        context_.caseModel().loadImage(dicom_path_->text().toStdString(), uid.toStdString());
        QApplication::restoreOverrideCursor();
        context_.caseChanged(CaseChange::IMAGE);
        context_.say("CBCT loaded");
    } catch (const std::exception& e) {
        QApplication::restoreOverrideCursor();
        context_.say(QString("Cannot load the CBCT: %1").arg(e.what()), true);
    }
}

void LoadImageStep::caseChanged(CaseChange what) {
    if (what != CaseChange::IMAGE) return;
    const auto& img = *context_.caseModel().image();
    dicom_path_->setText(QString::fromStdString(img.dicom_dir.string()));
    warnings_->clear();
    for (const auto& w : img.warnings) warnings_->addItem(QString::fromStdString(w));
    if (img.warnings.empty()) warnings_->addItem("(none)");
    image_summary_->setText(
        QString("%1\n%2×%3×%4 voxels of %5 mm, HU %6..%7\nFiducials: %8 found, %9 ordered by the tube layout%10")
            .arg(QString::fromStdString(img.series.description))
            .arg(img.series.dims.x()).arg(img.series.dims.y()).arg(img.series.dims.z())
            .arg(fmt(img.series.spacing.x()))
            .arg(img.series.hu_min).arg(img.series.hu_max)
            .arg(img.beads_found).arg(img.fiducials_mm.size())
            .arg(img.truth ? "\nPhantom truth found: anatomy from truth.json" : ""));
}

}  // namespace trident::gui
