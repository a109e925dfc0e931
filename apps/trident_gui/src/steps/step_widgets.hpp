#pragma once
// Small helpers shared by the step pages, the QA console and the window: number formats, named controls and
// the alarm style.
#include <Eigen/Core>
#include <QString>

class QDoubleSpinBox;
class QPushButton;
class QWidget;

namespace trident::gui {

// A label that warns: white on red.
inline constexpr const char* kAlarmStyle = "color: white; background: #a02020; padding: 4px;";

QString fmt(double v, int prec = 2);
QString fmt(const Eigen::Vector3d& v);  // "(x, y, z)" to 0.1
// A push button with the object name that tests and the QA driver look it up by.
QPushButton* button(const QString& text, const char* name, QWidget* parent);
// A spin box for one image-frame coordinate (mm).
QDoubleSpinBox* coordinate(const char* name, QWidget* parent);

}  // namespace trident::gui
