#include "panels.hpp"

#include <QApplication>
#include <QGridLayout>
#include <QGroupBox>
#include <QPainter>
#include <QStyle>
#include <QVBoxLayout>
#include <cmath>

#include "trident/planning/geometry.hpp"

namespace trident::gui {

namespace {

QString stateName(navigation::GuidanceState s) { return QString::fromUtf8(navigation::toString(s)); }

QColor stateColour(const QString& state) {
    if (state == "VALID") return QColor(40, 170, 70);
    if (state == "DEGRADED") return QColor(230, 150, 20);
    return QColor(200, 40, 40);
}

// Re-styling re-polishes the widget and relayouts its parent: only when the sheet changes.
void restyle(QWidget* w, const QString& sheet) {
    if (w->styleSheet() != sheet) w->setStyleSheet(sheet);
}

}  // namespace

TargetView::TargetView(QWidget* parent) : QWidget(parent) {
    setMinimumSize(260, 260);
    setObjectName("targetView");
}

void TargetView::setGuidance(const std::optional<navigation::NavigationFrame>& frame,
                             const navigation::PlannedAxis* plan) {
    frame_ = frame;
    plan_ = plan ? std::optional<navigation::PlannedAxis>(*plan) : std::nullopt;
    if (!frame) {
        state_ = "NO GUIDANCE";
        reason_ = plan ? "navigation not started" : "no plan";
    } else {
        state_ = stateName(frame->state);
        reason_ = QString::fromStdString(frame->reason);
    }
    // Repaint only when the picture changes: the state, the numbers as shown, the dot and the axis line
    // (0.05 mm is a fraction of a pixel at 4 mm to the ring).
    QString key = state_ + "|" + reason_;
    if (frame_ && frame_->guidance && frame_->state != navigation::GuidanceState::INVALID && plan_) {
        const auto& g = *frame_->guidance;
        const Eigen::Vector3d off = g.tip_mm - plan_->entry_mm;
        const auto q = [](double v) { return QString::number(std::lround(v / 0.05)); };
        key += "|" + numbersText() + "|" + q(off.x()) + q(off.y()) + q(off.z()) + "|" + q(g.axis.x() * 10.0) +
               q(g.axis.y() * 10.0) + q(g.axis.z() * 10.0) + "|" + q(g.depth_mm);
    }
    if (key == drawn_) return;
    drawn_ = key;
    update();
}

QString TargetView::numbersText() const {
    if (!frame_ || !frame_->guidance || frame_->state == navigation::GuidanceState::INVALID) return "--";
    const auto& g = *frame_->guidance;
    return QString("lateral %1 mm | angle %2 deg | to apex %3 mm")
        .arg(g.lateral_mm, 0, 'f', 2)
        .arg(g.angle_deg, 0, 'f', 1)
        .arg(g.depth_to_apex_mm, 0, 'f', 1);
}

void TargetView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), QColor(12, 14, 20));
    const bool live = frame_ && frame_->guidance && frame_->state != navigation::GuidanceState::INVALID;
    // Banner: state in large type, with the reason when it is not VALID.
    QFont big = font();
    big.setBold(true);
    big.setPixelSize(std::max(16, std::min(height() / 14, width() / 11)));
    p.setFont(big);
    const int banner = big.pixelSize() + 14;
    p.fillRect(QRect(0, 0, width(), banner), stateColour(state_));
    p.setPen(Qt::white);
    p.drawText(QRect(8, 0, width() - 16, banner), Qt::AlignVCenter | Qt::AlignLeft, state_);
    QFont small = font();
    small.setPixelSize(std::max(11, height() / 36));
    if (!reason_.isEmpty() && state_ != "VALID") {
        p.setFont(small);
        p.drawText(QRect(8, banner, width() - 16, small.pixelSize() + 8), Qt::AlignLeft | Qt::AlignVCenter,
                   reason_);
    }
    // Bull's eye: 1 mm rings up to 4 mm, the gauge on the right.
    const int gauge_w = std::max(40, width() / 9);
    const QRectF area(10, banner + small.pixelSize() + 12, width() - gauge_w - 30, height() - banner - small.pixelSize() - std::max(16, height() / 14) - 60);
    const double radius = std::max(10.0, std::min(area.width(), area.height()) / 2.0);
    const QPointF c = area.center();
    const double px_per_mm = radius / 4.0;
    p.setPen(QPen(QColor(90, 100, 120), 1));
    for (int r = 1; r <= 4; ++r) p.drawEllipse(c, r * px_per_mm, r * px_per_mm);
    p.drawLine(c - QPointF(radius, 0), c + QPointF(radius, 0));
    p.drawLine(c - QPointF(0, radius), c + QPointF(0, radius));
    p.setPen(QPen(QColor(60, 200, 255), 2));
    p.drawEllipse(c, 0.5 * px_per_mm, 0.5 * px_per_mm);
    const QRectF gauge(width() - gauge_w - 12, area.top(), gauge_w, area.height());
    p.setPen(QPen(QColor(120, 130, 150), 1));
    p.drawRect(gauge);
    if (live && plan_) {
        const auto& g = *frame_->guidance;
        Eigen::Vector3d e1, e2;
        planning::perpendicularBasis(plan_->direction(), e1, e2);
        const Eigen::Vector3d off = g.tip_mm - plan_->entry_mm;
        const auto clampToRing = [&](QPointF q) {
            const QPointF d = q - c;
            const double len = std::hypot(d.x(), d.y());
            return len > radius ? c + d * (radius / len) : q;
        };
        const QPointF tip = clampToRing(c + QPointF(off.dot(e1), -off.dot(e2)) * px_per_mm);
        // The axis error: where the drill axis, continued 10 mm, would pass.
        const Eigen::Vector3d ahead = off + 10.0 * g.axis;
        const QPointF tail = clampToRing(c + QPointF(ahead.dot(e1), -ahead.dot(e2)) * px_per_mm);
        const QColor col = stateColour(state_);
        p.setPen(QPen(col.lighter(130), 3));
        p.drawLine(tip, tail);
        p.setBrush(col.lighter(130));
        p.drawEllipse(tip, 7, 7);
        p.setBrush(Qt::NoBrush);
        // Depth gauge: entry at the top, apex at the bottom line.
        const double len = plan_->length();
        const double frac = std::clamp(g.depth_mm / std::max(len, 1e-6), -0.1, 1.1);
        const double top = gauge.top() + 0.05 * gauge.height(), bottom = gauge.bottom() - 0.1 * gauge.height();
        const double y = top + frac * (bottom - top);
        p.fillRect(QRectF(gauge.left() + 2, top, gauge.width() - 4, std::max(0.0, y - top)),
                   g.depth_to_apex_mm < 1.0 ? QColor(220, 60, 40) : QColor(60, 160, 90));
        p.setPen(QPen(QColor(255, 255, 255), 2));
        p.drawLine(QPointF(gauge.left() - 4, bottom), QPointF(gauge.right() + 4, bottom));
    }
    // The numbers, large: three columns (lateral offset, angle error, depth to apex).
    QFont num = font();
    num.setBold(true);
    num.setPixelSize(std::max(14, std::min(height() / 14, (width() - 16) / 16)));
    const int num_h = num.pixelSize() + 6;
    const int top = height() - num_h - small.pixelSize() - 12;
    const QString values[3] = {
        live ? QString::number(frame_->guidance->lateral_mm, 'f', 1) + " mm" : "--",
        live ? QString::number(frame_->guidance->angle_deg, 'f', 1) + "°" : "--",
        live ? QString::number(frame_->guidance->depth_to_apex_mm, 'f', 1) + " mm" : "--"};
    const QString names[3] = {"lateral", "angle", "to apex"};
    const int col_w = (width() - 16) / 3;
    for (int i = 0; i < 3; ++i) {
        p.setFont(num);
        p.setPen(live ? QColor(240, 240, 240) : QColor(120, 120, 120));
        p.drawText(QRect(8 + i * col_w, top, col_w, num_h), Qt::AlignCenter, values[i]);
        p.setFont(small);
        p.setPen(QColor(170, 170, 170));
        p.drawText(QRect(8 + i * col_w, top + num_h, col_w, small.pixelSize() + 6), Qt::AlignCenter, names[i]);
    }
}

PanoramicView::PanoramicView(QWidget* parent) : QWidget(parent) {
    setObjectName("panoramicView");
    setMinimumSize(160, 120);
}

void PanoramicView::setPanoramic(std::optional<Panoramic> pano) {
    pano_ = std::move(pano);
    image_ = QImage();
    scaled_ = QPixmap();
    if (pano_) {
        image_ = QImage(pano_->width, pano_->height, QImage::Format_Grayscale8);
        for (int r = 0; r < pano_->height; ++r) {
            uchar* row = image_.scanLine(r);
            for (int u = 0; u < pano_->width; ++u) {
                const double hu = pano_->hu[static_cast<std::size_t>(r) * static_cast<std::size_t>(pano_->width) +
                                            static_cast<std::size_t>(u)];
                row[u] = static_cast<uchar>(std::clamp((hu + 400.0) / 3000.0 * 255.0, 0.0, 255.0));
            }
        }
    }
    update();
}

void PanoramicView::setPlan(const std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& entry_apex) {
    plan_ = entry_apex;
    update();
}

void PanoramicView::setTip(const std::optional<Eigen::Vector3d>& tip) {
    if (!tip && !tip_) return;
    tip_ = tip;
    update();
}

namespace {
// The reformat fitted in the widget, keeping its aspect ratio.
QRectF fitted(const QWidget* w, const QImage& image) {
    const double s = std::min(static_cast<double>(w->width()) / image.width(), static_cast<double>(w->height()) / image.height());
    return {(w->width() - image.width() * s) / 2.0, (w->height() - image.height() * s) / 2.0, image.width() * s,
            image.height() * s};
}
}  // namespace

QPointF PanoramicView::toWidget(const Eigen::Vector3d& p) const {
    const QRectF r = fitted(this, image_);
    const double s = r.width() / image_.width();
    const Eigen::Vector3d l = pano_->locate(p);
    return {r.left() + l.x() * s, r.top() + l.y() * s};
}

void PanoramicView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(10, 10, 14));
    if (!pano_) {
        p.setPen(Qt::gray);
        p.drawText(rect(), Qt::AlignCenter, "Panoramic: no image");
        return;
    }
    const QRectF r = fitted(this, image_);
    if (scaled_.size() != r.size().toSize()) {
        scaled_ = QPixmap::fromImage(image_.scaled(r.size().toSize(), Qt::IgnoreAspectRatio, Qt::SmoothTransformation));
    }
    p.drawPixmap(r.topLeft(), scaled_);
    p.setRenderHint(QPainter::Antialiasing);
    if (plan_) {
        p.setPen(QPen(QColor(60, 200, 255), 3));
        p.drawLine(toWidget(plan_->first), toWidget(plan_->second));
    }
    if (tip_) {
        const QPointF t = toWidget(*tip_);
        p.setPen(QPen(QColor(255, 220, 40), 2));
        p.drawLine(t + QPointF(-7, 0), t + QPointF(7, 0));
        p.drawLine(t + QPointF(0, -7), t + QPointF(0, 7));
    }
    QFont font = p.font();
    font.setBold(true);
    p.setFont(font);
    p.setPen(QColor(255, 255, 160));
    p.drawText(QRectF(r.left() + 4, r.top() + 2, 200, 18), Qt::AlignLeft, "Panoramic");
    p.drawText(QRectF(r.left() + 4, r.center().y() - 9, 20, 18), Qt::AlignLeft, "R");
    p.drawText(QRectF(r.right() - 24, r.center().y() - 9, 20, 18), Qt::AlignRight, "L");
}

StatusPanel::StatusPanel(QWidget* parent) : QWidget(parent) {
    setObjectName("statusPanel");
    auto* layout = new QVBoxLayout(this);
    alarm_ = new QLabel(this);
    alarm_->setObjectName("alarmBanner");
    alarm_->setWordWrap(true);
    alarm_->setMinimumHeight(48);
    QFont f = alarm_->font();
    f.setPointSize(13);
    f.setBold(true);
    alarm_->setFont(f);
    layout->addWidget(alarm_);
    tracker_ = new QLabel(this);
    tracker_->setObjectName("trackerState");
    tracker_->setWordWrap(true);
    layout->addWidget(tracker_);
    auto* cams = new QGroupBox("Cameras", this);
    cams->setLayout(new QGridLayout);
    cameras_box_ = cams;
    layout->addWidget(cams);
    auto* tools = new QGroupBox("Tools", this);
    tools->setLayout(new QGridLayout);
    tools_box_ = tools;
    layout->addWidget(tools);
    rates_ = new QLabel(this);
    rates_->setObjectName("rates");
    layout->addWidget(rates_);
    registration_ = new QLabel("Registration: not done", this);
    registration_->setObjectName("registrationQuality");
    layout->addWidget(registration_);
    log_ = new QListWidget(this);
    log_->setObjectName("eventLog");
    log_->setWordWrap(true);
    layout->addWidget(log_, 1);
    setMinimumWidth(260);
}

QLabel* StatusPanel::row(std::map<std::string, QLabel*>& rows, std::map<std::string, QLabel*>& icons, QWidget* box,
                         const std::string& name) {
    if (auto it = rows.find(name); it != rows.end()) return it->second;
    auto* grid = static_cast<QGridLayout*>(box->layout());
    const int r = grid->rowCount();
    auto* icon = new QLabel(box);
    auto* text = new QLabel(box);
    text->setObjectName(QString::fromStdString("status_" + name));
    QFont f = text->font();
    f.setPointSize(11);
    f.setBold(true);
    text->setFont(f);
    text->setWordWrap(true);
    grid->addWidget(icon, r, 0);
    grid->addWidget(text, r, 1);
    grid->setColumnStretch(1, 1);
    icons[name] = icon;
    rows[name] = text;
    return text;
}

void StatusPanel::update(const TrackingSnapshot& s, double display_fps, double screen_latency_ms) {
    auto* style = QApplication::style();
    const auto setIcon = [&](QLabel* l, QStyle::StandardPixmap pm) {
        if (l->property("icon").toInt() == static_cast<int>(pm) + 1) return;  // only when the status changed
        l->setProperty("icon", static_cast<int>(pm) + 1);
        l->setPixmap(style->standardIcon(pm).pixmap(20, 20));
    };
    if (!s.running) {
        tracker_->setText("<b>Tracker: NOT RUNNING</b><br>" + QString::fromStdString(s.error).toHtmlEscaped());
        restyle(tracker_, "color: #ff6060;");
    } else if (!s.error.empty()) {  // running, but the tracking loop is stuck in a plugin call
        tracker_->setText("<b>Tracker: STALLED</b><br>" + QString::fromStdString(s.error).toHtmlEscaped());
        restyle(tracker_, "color: #ff6060;");
    } else {
        tracker_->setText(QString("Tracker: running, %1 frames").arg(s.frames));
        restyle(tracker_, "");
    }
    for (const auto& [name, status] : s.cameras) {
        QLabel* text = row(camera_rows_, camera_icons_, cameras_box_, name);
        const QString st = QString::fromUtf8(std::string(toString(status)).c_str());
        text->setText(QString::fromStdString(name) + ": " + st);
        text->setProperty("status", st);
        setIcon(camera_icons_[name], status == CameraStatus::OK        ? QStyle::SP_DialogApplyButton
                                     : status == CameraStatus::BLOCKED ? QStyle::SP_MessageBoxWarning
                                                                       : QStyle::SP_MessageBoxCritical);
        restyle(text, status == CameraStatus::OK ? "color: #60d060;" : "color: #ffb040;");
    }
    for (const auto& t : s.tools) {
        QLabel* text = row(tool_rows_, tool_icons_, tools_box_, t.name);
        const QString st = QString::fromUtf8(std::string(toString(t.status)).c_str());
        QString line = QString::fromStdString(t.name) + ": " + st + QString("\n%1 Hz").arg(t.rate_hz, 0, 'f', 0);
        if (!t.cameras_used.empty()) line += QString(", %1 cameras").arg(t.cameras_used.size());
        if (t.fre_mm) line += QString(", FRE %1 mm").arg(*t.fre_mm, 0, 'f', 2);
        text->setText(line);
        text->setProperty("status", st);
        const bool ok = t.status == ToolStatus::OK;
        const bool usable = isUsable(t.status);
        setIcon(tool_icons_[t.name], ok ? QStyle::SP_DialogApplyButton
                                     : usable ? QStyle::SP_MessageBoxWarning
                                              : QStyle::SP_MessageBoxCritical);
        restyle(text, ok ? "color: #60d060;" : usable ? "color: #ffb040;" : "color: #ff6060;");
    }
    rates_->setText(QString("Tracking %1 Hz (nominal %2)\nLatency to screen %3 ms\nLatency to tracking %4 ms\n"
                            "Display %5 fps (3D on change)")
                        .arg(s.frame_rate_hz, 0, 'f', 1)
                        .arg(s.nominal_rate_hz, 0, 'f', 0)
                        .arg(screen_latency_ms < 0 ? QString("--") : QString::number(screen_latency_ms, 'f', 1))
                        .arg(s.latency_ms < 0 ? 0.0 : s.latency_ms, 0, 'f', 1)
                        .arg(display_fps, 0, 'f', 1));
    QStringList alarms;
    if (!s.running) alarms << "TRACKER NOT RUNNING";
    if (s.running && !s.error.empty()) alarms << "TRACKER STALLED";
    if (s.navigation) {
        for (const auto& a : s.navigation->alarms) alarms << QString::fromStdString(a.message);
        if (s.navigation->state == navigation::GuidanceState::INVALID)
            alarms << "GUIDANCE INVALID: " + QString::fromStdString(s.navigation->reason);
    }
    for (const auto& [name, status] : s.cameras) {
        if (status != CameraStatus::OK)
            alarms << QString("Camera %1 %2").arg(QString::fromStdString(name)).arg(std::string(toString(status)).c_str());
    }
    alarms.removeDuplicates();
    if (alarms.isEmpty()) {
        alarm_->setText("No alarms");
        restyle(alarm_, "background: #1d3a24; color: #a0e0a0; padding: 6px; border-radius: 4px;");
    } else {
        alarm_->setText("⚠ " + alarms.join("\n⚠ "));
        restyle(alarm_, "background: #a01818; color: white; padding: 6px; border-radius: 4px;");
    }
}

void StatusPanel::setRegistration(std::optional<double> fre, std::optional<double> tre) {
    if (!fre) {
        registration_->setText("Registration: not done");
        return;
    }
    registration_->setText(QString("Registration: FRE %1 mm\npredicted TRE %2 mm").arg(*fre, 0, 'f', 2).arg(tre.value_or(0.0), 0, 'f', 2));
}

void StatusPanel::addEvents(const std::vector<TrackingService::LoggedEvent>& events) {
    for (const auto& e : events) {
        auto* item = new QListWidgetItem(QString("[%1] %2: %3")
                                             .arg(kernel::toString(e.event.severity))
                                             .arg(QString::fromStdString(e.event.source))
                                             .arg(QString::fromStdString(e.event.message)));
        if (e.event.severity == kernel::Severity::Alarm) item->setForeground(QColor(255, 90, 90));
        if (e.event.severity == kernel::Severity::Warning) item->setForeground(QColor(255, 180, 60));
        log_->addItem(item);
    }
    while (log_->count() > 200) delete log_->takeItem(0);
    if (!events.empty()) log_->scrollToBottom();
}

QString StatusPanel::cameraText(const std::string& camera) const {
    const auto it = camera_rows_.find(camera);
    return it == camera_rows_.end() ? QString() : it->second->property("status").toString();
}

QString StatusPanel::toolText(const std::string& tool) const {
    const auto it = tool_rows_.find(tool);
    return it == tool_rows_.end() ? QString() : it->second->text();
}

QString StatusPanel::alarmText() const { return alarm_->text(); }

}  // namespace trident::gui
