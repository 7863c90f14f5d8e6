#include "ui/charts/heading_chart.h"

#include <QAreaSeries>
#include <QChart>
#include <QLegend>
#include <QLegendMarker>
#include <QLineSeries>
#include <QMouseEvent>
#include <QValueAxis>
#include <algorithm>
#include <cmath>

#include "ui/view3d/cloud_view.h"

namespace boresight::ui {

namespace {

QColor LineColor(int line_id, int alpha) {
  unsigned char rgb[3];
  CategoryColor(line_id, rgb);
  return QColor(rgb[0], rgb[1], rgb[2], alpha);
}

// At most `max_points` samples of (x, y) for display.
QList<QPointF> Decimate(const std::vector<double>& x, const std::vector<double>& y,
                        std::size_t max_points) {
  QList<QPointF> out;
  const std::size_t n = std::min(x.size(), y.size());
  const std::size_t step = std::max<std::size_t>(1, n / std::max<std::size_t>(1, max_points));
  for (std::size_t i = 0; i < n; i += step) out.append(QPointF(x[i], y[i]));
  return out;
}

}  // namespace

HeadingChart::HeadingChart(QWidget* parent) : QChartView(parent) {
  setRenderHint(QPainter::Antialiasing);
  setMinimumSize(240, 200);
  auto* chart = new QChart();
  chart->setTitle(tr("Heading and height over time"));
  chart->legend()->setVisible(true);
  chart->legend()->setAlignment(Qt::AlignBottom);
  chart->setMargins(QMargins(4, 4, 4, 4));
  setChart(chart);
  Rebuild();
}

int HeadingChart::series_point_count() const {
  return heading_series_ ? static_cast<int>(heading_series_->count()) : 0;
}

void HeadingChart::SetData(const HeadingChartData& data) {
  data_ = data;
  Rebuild();
}

void HeadingChart::SetSelectedLine(int line_id) {
  if (selected_line_ == line_id) return;
  selected_line_ = line_id;
  Rebuild();
}

void HeadingChart::Rebuild() {
  QChart* c = chart();
  c->removeAllSeries();
  for (QAbstractAxis* axis : c->axes()) {
    c->removeAxis(axis);
    delete axis;
  }
  axis_time_ = new QValueAxis();
  axis_time_->setTitleText(tr("time since start (s)"));
  axis_heading_ = new QValueAxis();
  axis_heading_->setTitleText(tr("heading (deg)"));
  axis_heading_->setRange(-180, 180);
  axis_heading_->setTickCount(9);
  axis_height_ = new QValueAxis();
  axis_height_->setTitleText(tr("height (m)"));
  c->addAxis(axis_time_, Qt::AlignBottom);
  c->addAxis(axis_heading_, Qt::AlignLeft);
  c->addAxis(axis_height_, Qt::AlignRight);

  const double t0 = data_.time_s.empty() ? 0.0 : data_.time_s.front();
  const double t1 = data_.time_s.empty() ? 1.0 : data_.time_s.back();
  axis_time_->setRange(t0, std::max(t1, t0 + 1.0));

  // Bands: flight lines coloured, the turns between them grey.
  auto add_band = [&](double begin, double end, const QColor& color, const QString& name) {
    auto* upper = new QLineSeries();
    upper->append(begin, 180);
    upper->append(end, 180);
    auto* lower = new QLineSeries();
    lower->append(begin, -180);
    lower->append(end, -180);
    auto* band = new QAreaSeries(upper, lower);
    band->setName(name);
    band->setBrush(color);
    band->setPen(Qt::NoPen);
    c->addSeries(band);
    band->attachAxis(axis_time_);
    band->attachAxis(axis_heading_);
    return band;
  };
  std::vector<LineSpan> lines = data_.lines;
  std::sort(lines.begin(), lines.end(),
            [](const LineSpan& a, const LineSpan& b) { return a.begin_s < b.begin_s; });
  double cursor = t0;
  bool turn_named = false;
  for (const LineSpan& line : lines) {
    if (line.begin_s > cursor) {
      QAreaSeries* turn = add_band(cursor, line.begin_s, QColor(150, 150, 150, 60), tr("turns"));
      if (turn_named) c->legend()->markers(turn).front()->setVisible(false);
      turn_named = true;
    }
    const int alpha = (selected_line_ < 0 || selected_line_ == line.line_id) ? 90 : 30;
    QAreaSeries* band = add_band(line.begin_s, line.end_s, LineColor(line.line_id, alpha),
                                 tr("line %1").arg(line.line_id));
    if (selected_line_ == line.line_id) {
      band->setPen(QPen(LineColor(line.line_id, 255), 2));
    }
    cursor = std::max(cursor, line.end_s);
  }
  if (!lines.empty() && cursor < t1) {
    QAreaSeries* turn = add_band(cursor, t1, QColor(150, 150, 150, 60), tr("turns"));
    if (turn_named) c->legend()->markers(turn).front()->setVisible(false);
  }

  heading_series_ = new QLineSeries();
  heading_series_->setName(tr("heading"));
  heading_series_->setPen(QPen(QColor(30, 30, 30), 1.5));
  heading_series_->replace(Decimate(data_.time_s, data_.heading_deg, 4000));
  c->addSeries(heading_series_);
  heading_series_->attachAxis(axis_time_);
  heading_series_->attachAxis(axis_heading_);

  auto* height_series = new QLineSeries();
  height_series->setName(tr("height"));
  height_series->setPen(QPen(QColor(40, 110, 200), 1.5, Qt::DashLine));
  height_series->replace(Decimate(data_.time_s, data_.height_m, 4000));
  c->addSeries(height_series);
  height_series->attachAxis(axis_time_);
  height_series->attachAxis(axis_height_);
  if (!data_.height_m.empty()) {
    const auto [lo, hi] = std::minmax_element(data_.height_m.begin(), data_.height_m.end());
    const double pad = std::max(1.0, 0.1 * (*hi - *lo));
    axis_height_->setRange(*lo - pad, *hi + pad);
  } else {
    axis_height_->setRange(0, 1);
  }
}

void HeadingChart::mousePressEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton && !data_.lines.empty()) {
    const QPointF value = chart()->mapToValue(event->position(), heading_series_);
    for (const LineSpan& line : data_.lines) {
      if (value.x() >= line.begin_s && value.x() <= line.end_s) {
        emit lineClicked(line.line_id);
        break;
      }
    }
  }
  QChartView::mousePressEvent(event);
}

}  // namespace boresight::ui
