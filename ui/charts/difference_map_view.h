#pragma once
// The strip-difference map tab (core/qa/strip_difference.h): the raster of height differences
// between overlapping lines on planar cells, coloured on a diverging scale in cm (blue: the
// later line lower, red: higher), its histogram and RMS, with the initial or the calibrated
// extrinsics (toggle) and for all line pairs or one; the histogram shows both on the shown
// map's scale. The same pictures go into the HTML report.

#include <QImage>
#include <QString>
#include <QWidget>
#include <memory>

#include "core/qa/strip_difference.h"

class QChartView;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineSeries;
class QValueAxis;

namespace boresight::ui {

// A picture of `map`: one square per cell (north up), each the mean dz of the selected pairs
// in it (line_a < 0: all pairs), on the scale +-half_range_m; a colour bar in cm and `title`
// above. About `target_px` pixels on its longer side (very large maps are averaged down).
QImage RenderDifferenceMap(const StripDifferenceMap& map, int line_a, int line_b,
                           double half_range_m, const QString& title, int target_px = 640);
// The colour scale of a map: the 95th percentile of its |dz| rounded up to 1, 2 or 5 times a
// power of ten, at least 1 cm, m (each map its own: a calibration shrinks it a hundredfold).
double DifferenceScaleM(const StripDifferenceMap* map);
// "RMS 3.21 cm (mean +0.40 cm) over 1234 cells", or "no overlapping planar cells".
QString DifferenceSummary(const StripDifferenceMap* map);

class DifferenceMapView : public QWidget {
  Q_OBJECT

 public:
  explicit DifferenceMapView(QWidget* parent = nullptr);

  // Null maps: none computed (yet); a null calibrated map: no calibration.
  void SetMaps(std::shared_ptr<const StripDifferenceMap> initial,
               std::shared_ptr<const StripDifferenceMap> calibrated);
  void ShowCalibrated(bool calibrated);
  bool showing_calibrated() const;
  void SetCellSize(double cell_size_m);  // shown in the spin box, no signal

  // What is shown (tests, report): the (cell, pair) differences of the shown map under the
  // pair selection, the before/after summary, the raster of either map as drawn.
  std::size_t shown_cell_count() const;
  QString summary_text() const;
  QImage MapImage(bool calibrated) const;
  QChartView* histogram_view() const { return histogram_view_; }
  const StripDifferenceMap* map(bool calibrated) const;

 signals:
  void cellSizeEdited(double cell_size_m);

 protected:
  void resizeEvent(QResizeEvent* event) override;

 private:
  void RebuildPairs();
  void Redraw();
  void SelectedPair(int* line_a, int* line_b) const;

  std::shared_ptr<const StripDifferenceMap> initial_;
  std::shared_ptr<const StripDifferenceMap> calibrated_;
  QComboBox* shown_ = nullptr;
  QComboBox* pairs_ = nullptr;
  QDoubleSpinBox* cell_size_ = nullptr;
  QLabel* summary_ = nullptr;
  QLabel* image_ = nullptr;
  QImage picture_;  // the raster as rendered, before fitting to the label
  QChartView* histogram_view_ = nullptr;
  QLineSeries* histogram_initial_ = nullptr;
  QLineSeries* histogram_calibrated_ = nullptr;
  QValueAxis* axis_x_ = nullptr;
  QValueAxis* axis_y_ = nullptr;
};

}  // namespace boresight::ui
