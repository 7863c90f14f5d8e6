#include "ui/panels/slider_spin.h"

#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QSlider>
#include <algorithm>
#include <cmath>

namespace boresight::ui {

namespace {
constexpr int kSteps = 1000;
}

SliderSpin::SliderSpin(const QString& label, const QString& unit, double minimum, double maximum,
                       int decimals, QWidget* parent)
    : QWidget(parent) {
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  auto* name = new QLabel(label, this);
  name->setMinimumWidth(96);
  layout->addWidget(name);
  slider_ = new QSlider(Qt::Horizontal, this);
  slider_->setRange(0, kSteps);
  layout->addWidget(slider_, 1);
  spin_ = new QDoubleSpinBox(this);
  spin_->setDecimals(decimals);
  spin_->setSingleStep(std::pow(10.0, -decimals) * (decimals > 0 ? 10 : 1));
  spin_->setKeyboardTracking(false);
  if (!unit.isEmpty()) spin_->setSuffix(" " + unit);
  spin_->setMinimumWidth(88);
  layout->addWidget(spin_);
  SetRange(minimum, maximum);

  connect(slider_, &QSlider::valueChanged, this, [this](int position) {
    if (updating_) return;
    updating_ = true;
    spin_->setValue(FromSlider(position));
    updating_ = false;
    emit valueChanged(spin_->value());
  });
  connect(spin_, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this](double v) {
    if (updating_) return;
    updating_ = true;
    slider_->setValue(ToSlider(v));
    updating_ = false;
    emit valueChanged(v);
  });
}

double SliderSpin::value() const { return spin_->value(); }

void SliderSpin::SetValueSilently(double value) {
  const QSignalBlocker block_spin(spin_);
  const QSignalBlocker block_slider(slider_);
  if (value < minimum_ || value > maximum_) {
    SetRange(std::min(minimum_, value), std::max(maximum_, value));
  }
  spin_->setValue(value);
  slider_->setValue(ToSlider(value));
}

void SliderSpin::SetRange(double minimum, double maximum) {
  minimum_ = minimum;
  maximum_ = std::max(maximum, minimum + 1e-9);
  const QSignalBlocker block(spin_);
  spin_->setRange(minimum_, maximum_);
}

int SliderSpin::ToSlider(double value) const {
  const double t = (value - minimum_) / (maximum_ - minimum_);
  return static_cast<int>(std::lround(std::clamp(t, 0.0, 1.0) * kSteps));
}

double SliderSpin::FromSlider(int position) const {
  return minimum_ + (maximum_ - minimum_) * position / kSteps;
}

}  // namespace boresight::ui
