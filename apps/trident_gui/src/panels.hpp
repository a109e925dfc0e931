#pragma once
// Qt-only panels: the target view down the planned axis, and the tracking status panel.
#include <QLabel>
#include <QListWidget>
#include <QPixmap>
#include <QWidget>
#include <map>
#include <optional>
#include <string>

#include "trident/gui/panoramic.hpp"
#include "trident/gui/tracking_service.hpp"
#include "trident/navigation/navigator.hpp"

namespace trident::gui {

// Looks down the planned axis (entry at the centre): the tip's lateral offset as a dot, the drill axis
// error as a line, a depth gauge to the apex, and the numbers in large type (readable from 2 m). Shows
// nothing as live unless the guidance is VALID or DEGRADED.
class TargetView : public QWidget {
public:
    explicit TargetView(QWidget* parent = nullptr);
    void setGuidance(const std::optional<navigation::NavigationFrame>& frame, const navigation::PlannedAxis* plan);
    QString stateText() const { return state_; }
    QString numbersText() const;  // "lateral 0.42 mm | angle 1.3 deg | to apex 3.1 mm" (tests, logs)

protected:
    void paintEvent(QPaintEvent*) override;

private:
    std::optional<navigation::NavigationFrame> frame_;
    std::optional<navigation::PlannedAxis> plan_;
    QString state_ = "NO GUIDANCE", reason_;
    QString drawn_;  // what the last repaint showed, to skip repaints that would look the same
};

// The panoramic reformat along the fitted arch, with the plan and the drill tip projected onto it.
class PanoramicView : public QWidget {
public:
    explicit PanoramicView(QWidget* parent = nullptr);
    void setPanoramic(std::optional<Panoramic> pano);
    void setPlan(const std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& entry_apex);
    void setTip(const std::optional<Eigen::Vector3d>& tip);
    bool hasImage() const { return pano_.has_value(); }

protected:
    void paintEvent(QPaintEvent*) override;

private:
    QPointF toWidget(const Eigen::Vector3d& p) const;
    std::optional<Panoramic> pano_;
    QImage image_;
    std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> plan_;
    std::optional<Eigen::Vector3d> tip_;
    QPixmap scaled_;  // the reformat scaled to the widget, rebuilt on resize
};

class StatusPanel : public QWidget {
public:
    explicit StatusPanel(QWidget* parent = nullptr);
    // `screen_latency_ms`: capture -> drawn on screen, mean over the last second (-1: nothing drawn).
    void update(const TrackingSnapshot& s, double display_fps, double screen_latency_ms = -1.0);
    void setRegistration(std::optional<double> fre_rms_mm, std::optional<double> tre_mm);
    void addEvents(const std::vector<TrackingService::LoggedEvent>& events);
    // "OK" / "BLOCKED" / "MISSING" as shown for a camera (empty when unknown).
    QString cameraText(const std::string& camera) const;
    QString toolText(const std::string& tool) const;
    QString alarmText() const;

private:
    QLabel* row(std::map<std::string, QLabel*>& rows, std::map<std::string, QLabel*>& icons, QWidget* box,
                const std::string& name);
    QWidget* cameras_box_ = nullptr;
    QWidget* tools_box_ = nullptr;
    std::map<std::string, QLabel*> camera_rows_, camera_icons_, tool_rows_, tool_icons_;
    QLabel* tracker_ = nullptr;
    QLabel* rates_ = nullptr;
    QLabel* registration_ = nullptr;
    QLabel* alarm_ = nullptr;
    QListWidget* log_ = nullptr;
};

}  // namespace trident::gui
