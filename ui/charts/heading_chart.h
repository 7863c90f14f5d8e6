#pragma once
// Heading and height over time, with the segmented flight lines as coloured bands and the
// turns between them greyed. Clicking inside a band selects that line.

#include <QChartView>
#include <vector>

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

class HeadingChart : public QChartView {
  Q_OBJECT

 public:
  explicit HeadingChart(QWidget* parent = nullptr);

  void SetData(const HeadingChartData& data);
  void SetSelectedLine(int line_id);
  int selected_line() const { return selected_line_; }
  int series_point_count() const;  // heading samples drawn (tests)

 signals:
  void lineClicked(int line_id);

 protected:
  void mousePressEvent(QMouseEvent* event) override;

 private:
  void Rebuild();

  HeadingChartData data_;
  int selected_line_ = -1;
  QValueAxis* axis_time_ = nullptr;
  QValueAxis* axis_heading_ = nullptr;
  QValueAxis* axis_height_ = nullptr;
  QLineSeries* heading_series_ = nullptr;
};

}  // namespace boresight::ui
