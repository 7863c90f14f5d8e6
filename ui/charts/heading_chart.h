#pragma once
// Heading and height over time, with the segmented flight lines as coloured bands (each
// labelled with its line number at the top) and the turns between them greyed. Clicking
// inside a band selects that line.
//
// The heading is drawn wrap-free: the ±180° seam of the data is moved to the heading the
// flight spends least time at (WrapFreeHeadings), so a line flown at 180° is one flat stroke.

#include <QChartView>
#include <QList>
#include <QPointF>
#include <vector>

class QGraphicsSimpleTextItem;
class QValueAxis;
class QLineSeries;

namespace boresight::ui {

struct LineSpan {
  int line_id = 0;
  double begin_s = 0.0;  // since the start of the trajectory, s
  double end_s = 0.0;
};

struct HeadingChartData {
  std::vector<double> time_s;       // since the start of the trajectory, s
  std::vector<double> heading_deg;  // (-180, 180]
  std::vector<double> height_m;     // ellipsoidal or local up, m
  std::vector<LineSpan> lines;
};

// The headings (deg, any wrap) re-wrapped into one 360° window (seam_deg, seam_deg + 360]
// whose seam is the direction the samples visit least (1° bins, smoothed over ±10°), taken
// in [-270, 90) (a south seam gives (-180, 180], a north one (0, 360]). Lines never sit on
// the seam; only a turn through that direction crosses it. Returns the seam in `seam_deg`.
std::vector<double> WrapFreeHeadings(const std::vector<double>& heading_deg,
                                     double* seam_deg = nullptr);

class HeadingChart : public QChartView {
  Q_OBJECT

 public:
  explicit HeadingChart(QWidget* parent = nullptr);

  void SetData(const HeadingChartData& data);
  void SetSelectedLine(int line_id);
  int selected_line() const { return selected_line_; }
  int series_point_count() const;  // heading samples drawn (tests)
  // What is drawn (tests): the heading polylines (split only where a turn crosses the seam),
  // the heading axis range (deg), the legend's visible labels and the bands' labels.
  std::vector<QList<QPointF>> heading_segments() const;
  double heading_axis_min() const;
  double heading_axis_max() const;
  QStringList legend_labels() const;
  QStringList band_labels() const;

 signals:
  void lineClicked(int line_id);

 protected:
  void mousePressEvent(QMouseEvent* event) override;

 private:
  void Rebuild();
  void PlaceBandLabels();  // after every layout change of the plot area

  HeadingChartData data_;
  int selected_line_ = -1;
  QValueAxis* axis_time_ = nullptr;
  QValueAxis* axis_heading_ = nullptr;
  QValueAxis* axis_height_ = nullptr;
  std::vector<QLineSeries*> heading_series_;  // one per stretch without a seam crossing
  std::vector<QGraphicsSimpleTextItem*> band_labels_;
  std::vector<LineSpan> labelled_spans_;  // per band label
};

}  // namespace boresight::ui
