#pragma once
// Sliders with numeric boxes for the plane detection and association options and the six
// initial extrinsics. The panel edits copies; the session model owns the values.

#include <QWidget>
#include <array>
#include <map>
#include <string>

#include "core/geometry/pose.h"
#include "core/pipeline/pipeline.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QPushButton;

namespace boresight::ui {

class SliderSpin;

class TuningPanel : public QWidget {
  Q_OBJECT

 public:
  explicit TuningPanel(QWidget* parent = nullptr);

  // Shows `options` and `initial`; the extrinsic sliders span `reference` +- 5 deg / 0.5 m.
  void SetValues(const PipelineOptions& options, const Extrinsics& initial,
                 const Extrinsics& reference);
  // Writes the panel's detection and association fields (and beam groups) into `options`.
  void ApplyTo(PipelineOptions* options) const;
  Extrinsics extrinsics() const;
  bool auto_detect() const;
  // The last slider move's cost: `points` re-georeferenced and drawn; a preview draws
  // `points` of `display_points` while the slider moves.
  void SetRedrawTime(double georeference_ms, double draw_ms, std::size_t points,
                     std::size_t display_points, bool preview);
  QString redraw_time_text() const;
  // Detect planes needs an open flight and no running job; the extrinsics are those of an open
  // flight (without one they show the defaults, greyed).
  void SetState(bool has_flight, bool busy);

  SliderSpin* extrinsic_slider(int index) const { return extrinsic_sliders_[index]; }
  SliderSpin* distance_threshold_slider() const { return distance_threshold_; }
  // The widget that edits option `key` (PipelineOptionKeys), null when the panel has none; its
  // tooltip is the option's description (PipelineOptionDocOf).
  QWidget* option_widget(const std::string& key) const;
  QPushButton* detect_button() const { return detect_button_; }

  static constexpr double kAngleSpanDeg = 5.0;  // slider span either side of the reference
  static constexpr double kLeverSpanM = 0.5;

 signals:
  void extrinsicsEdited(const boresight::Extrinsics& extrinsics);
  void optionsEdited();
  void detectRequested();
  void autoDetectToggled(bool enabled);
  void resetExtrinsicsRequested();

 private:
  QComboBox* method_ = nullptr;
  SliderSpin* distance_threshold_ = nullptr;
  SliderSpin* iterations_ = nullptr;
  SliderSpin* min_points_ = nullptr;
  SliderSpin* voxel_size_ = nullptr;
  SliderSpin* beam_groups_ = nullptr;
  QLabel* first_round_ = nullptr;
  SliderSpin* normal_angle_ = nullptr;
  SliderSpin* plane_distance_ = nullptr;
  SliderSpin* extent_margin_ = nullptr;
  std::array<SliderSpin*, 6> extrinsic_sliders_{};
  QCheckBox* auto_detect_ = nullptr;
  QPushButton* detect_button_ = nullptr;
  QLabel* timing_ = nullptr;
  QWidget* extrinsics_box_ = nullptr;
  std::map<std::string, QWidget*> option_widgets_;
};

}  // namespace boresight::ui
