#include "steps/step_widgets.hpp"

#include <QDoubleSpinBox>
#include <QPushButton>

namespace trident::gui {

QString fmt(double v, int prec) { return QString::number(v, 'f', prec); }
QString fmt(const Eigen::Vector3d& v) { return QString("(%1, %2, %3)").arg(fmt(v.x(), 1), fmt(v.y(), 1), fmt(v.z(), 1)); }

QPushButton* button(const QString& text, const char* name, QWidget* parent) {
    auto* b = new QPushButton(text, parent);
    b->setObjectName(name);
    return b;
}

QDoubleSpinBox* coordinate(const char* name, QWidget* parent) {
    auto* s = new QDoubleSpinBox(parent);
    s->setObjectName(name);
    s->setRange(-500, 500);
    s->setDecimals(2);
    s->setSingleStep(0.5);
    return s;
}

}  // namespace trident::gui
