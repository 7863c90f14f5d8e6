#pragma once
// A labelled slider with a numeric box beside it, kept in sync. The slider has 1000 steps over
// [minimum, maximum]; the box shows `decimals` decimals and may be typed into.

#include <QWidget>

class QDoubleSpinBox;
class QLabel;
class QSlider;

namespace boresight::ui {

class SliderSpin : public QWidget {
  Q_OBJECT

 public:
  SliderSpin(const QString& label, const QString& unit, double minimum, double maximum,
             int decimals, QWidget* parent = nullptr);

  double value() const;
  // Sets the value without emitting valueChanged.
  void SetValueSilently(double value);
  void SetRange(double minimum, double maximum);
  QSlider* slider() const { return slider_; }
  QDoubleSpinBox* spin_box() const { return spin_; }

 signals:
  void valueChanged(double value);

 private:
  int ToSlider(double value) const;
  double FromSlider(int position) const;

  QSlider* slider_ = nullptr;
  QDoubleSpinBox* spin_ = nullptr;
  double minimum_ = 0.0;
  double maximum_ = 1.0;
  bool updating_ = false;
};

}  // namespace boresight::ui
