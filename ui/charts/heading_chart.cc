#include "ui/charts/heading_chart.h"

#include <QAreaSeries>
#include <QChart>
#include <QFontMetrics>
#include <QGraphicsSimpleTextItem>
#include <QLegend>
#include <QLegendMarker>
#include <QLineSeries>
#include <QMouseEvent>
#include <QValueAxis>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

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

// [0, 360)
double Wrap360(double deg) {
  const double w = std::fmod(deg, 360.0);
  return w < 0 ? w + 360.0 : w;
}

// The polyline cut wherever two neighbours are more than half a turn apart (a turn crossing
// the seam), so that no stroke runs across the chart.
std::vector<QList<QPointF>> SplitAtSeam(const QList<QPointF>& points) {
  std::vector<QList<QPointF>> out;
  for (const QPointF& p : points) {
    if (out.empty() || std::abs(p.y() - out.back().back().y()) > 180.0) out.emplace_back();
    out.back().append(p);
  }
  return out;
}

}  // namespace

std::vector<double> WrapFreeHeadings(const std::vector<double>& heading_deg, double* seam_deg) {
  constexpr int kBins = 360;   // 1 deg each
  constexpr int kSmooth = 10;  // +- bins
  std::array<double, kBins> count{};
  std::size_t finite = 0;
  for (double h : heading_deg) {
    if (!std::isfinite(h)) continue;
    count[static_cast<int>(Wrap360(h)) % kBins] += 1.0;
    ++finite;
  }
  double seam = 180.0;  // the data's own wrap when there is nothing to go by
  if (finite > 0) {
    std::array<double, kBins> smoothed{};
    for (int b = 0; b < kBins; ++b) {
      for (int k = -kSmooth; k <= kSmooth; ++k) smoothed[b] += count[(b + k + kBins) % kBins];
    }
    const double least = *std::min_element(smoothed.begin(), smoothed.end());
    // The middle of the longest circular run of least-visited bins.
    int best_start = 0, best_length = 0;
    for (int start = 0; start < kBins; ++start) {
      if (smoothed[start] > least || smoothed[(start + kBins - 1) % kBins] <= least) continue;
      int length = 0;
      while (length < kBins && smoothed[(start + length) % kBins] <= least) ++length;
      if (length > best_length) {
        best_length = length;
        best_start = start;
      }
    }
    if (best_length > 0 && best_length < kBins) {
      seam = Wrap360(best_start + 0.5 * best_length);
    }
  }
  // Window (low, low + 360] with low in [-270, 90): headings read as usual, in (-180, 180]
  // when the seam is south, in (0, 360] when it is north.
  const double seam_wrapped = Wrap360(seam);
  const double low = seam_wrapped < 90.0 ? seam_wrapped : seam_wrapped - 360.0;
  if (seam_deg != nullptr) *seam_deg = low;
  std::vector<double> out;
  out.reserve(heading_deg.size());
  for (double h : heading_deg) {
    double v = low + Wrap360(h - low);
    if (v <= low) v += 360.0;
    out.push_back(v);
  }
  return out;
}

HeadingChart::HeadingChart(QWidget* parent) : QChartView(parent) {
  setRenderHint(QPainter::Antialiasing);
  setMinimumSize(240, 200);
  auto* chart = new QChart();
  chart->setTitle(tr("Heading and height over time"));
  chart->legend()->setVisible(true);
  chart->legend()->setAlignment(Qt::AlignBottom);
  chart->setMargins(QMargins(4, 4, 4, 4));
  setChart(chart);
  connect(chart, &QChart::plotAreaChanged, this, [this] { PlaceBandLabels(); });
  // The axes are made once (replacing them on every rebuild left their old labels drawn).
  axis_time_ = new QValueAxis();
  axis_time_->setTitleText(tr("time since start (s)"));
  axis_heading_ = new QValueAxis();
  axis_heading_->setTitleText(tr("heading (deg)"));
  axis_heading_->setTickType(QValueAxis::TicksDynamic);
  axis_heading_->setTickAnchor(0.0);
  axis_heading_->setLabelFormat(QStringLiteral("%.0f"));
  axis_height_ = new QValueAxis();
  axis_height_->setTitleText(tr("height (m)"));
  chart->addAxis(axis_time_, Qt::AlignBottom);
  chart->addAxis(axis_heading_, Qt::AlignLeft);
  chart->addAxis(axis_height_, Qt::AlignRight);
  Rebuild();
}

int HeadingChart::series_point_count() const {
  int n = 0;
  for (const QLineSeries* s : heading_series_) n += static_cast<int>(s->count());
  return n;
}

std::vector<QList<QPointF>> HeadingChart::heading_segments() const {
  std::vector<QList<QPointF>> out;
  for (const QLineSeries* s : heading_series_) out.push_back(s->points());
  return out;
}

double HeadingChart::heading_axis_min() const { return axis_heading_->min(); }
double HeadingChart::heading_axis_max() const { return axis_heading_->max(); }

QStringList HeadingChart::legend_labels() const {
  QStringList out;
  for (QLegendMarker* m : chart()->legend()->markers()) {
    if (m->isVisible()) out << m->label();
  }
  return out;
}

QStringList HeadingChart::band_labels() const {
  QStringList out;
  for (const QGraphicsSimpleTextItem* item : band_labels_) {
    if (item->isVisible()) out << item->text();
  }
  return out;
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
  heading_series_.clear();
  for (QGraphicsSimpleTextItem* item : band_labels_) delete item;
  band_labels_.clear();
  labelled_spans_.clear();

  // The heading, wrap-free, and the axis range it needs (whole multiples of 45 deg).
  const std::vector<double> heading = WrapFreeHeadings(data_.heading_deg);
  double heading_min = -180.0, heading_max = 180.0;
  if (!heading.empty()) {
    const auto [lo, hi] = std::minmax_element(heading.begin(), heading.end());
    heading_min = 45.0 * std::floor((*lo - 5.0) / 45.0);
    heading_max = 45.0 * std::ceil((*hi + 5.0) / 45.0);
  }
  axis_heading_->setRange(heading_min, heading_max);
  axis_heading_->setTickInterval(heading_max - heading_min > 360.0 ? 90.0 : 45.0);

  const double t0 = data_.time_s.empty() ? 0.0 : data_.time_s.front();
  const double t1 = data_.time_s.empty() ? 1.0 : data_.time_s.back();
  axis_time_->setRange(t0, std::max(t1, t0 + 1.0));

  // Bands: flight lines coloured, the turns between them grey. Only the first turn band has a
  // legend entry; the lines are named on their bands (a legend of every line gets elided).
  auto add_band = [&](double begin, double end, const QColor& color, const QString& name,
                      bool in_legend) {
    auto* upper = new QLineSeries();
    upper->append(begin, heading_max);
    upper->append(end, heading_max);
    auto* lower = new QLineSeries();
    lower->append(begin, heading_min);
    lower->append(end, heading_min);
    auto* band = new QAreaSeries(upper, lower);
    band->setName(name);
    band->setBrush(color);
    band->setPen(Qt::NoPen);
    c->addSeries(band);
    band->attachAxis(axis_time_);
    band->attachAxis(axis_heading_);
    if (!in_legend) c->legend()->markers(band).front()->setVisible(false);
    return band;
  };
  std::vector<LineSpan> lines = data_.lines;
  std::sort(lines.begin(), lines.end(),
            [](const LineSpan& a, const LineSpan& b) { return a.begin_s < b.begin_s; });
  double cursor = t0;
  bool turn_named = false;
  const QColor turn_color(150, 150, 150, 60);
  for (const LineSpan& line : lines) {
    if (line.begin_s > cursor) {
      add_band(cursor, line.begin_s, turn_color, tr("turns"), !turn_named);
      turn_named = true;
    }
    const int alpha = (selected_line_ < 0 || selected_line_ == line.line_id) ? 90 : 30;
    QAreaSeries* band = add_band(line.begin_s, line.end_s, LineColor(line.line_id, alpha),
                                 tr("line %1").arg(line.line_id), false);
    if (selected_line_ == line.line_id) {
      band->setPen(QPen(LineColor(line.line_id, 255), 2));
    }
    auto* label = new QGraphicsSimpleTextItem(c);
    label->setZValue(10);
    band_labels_.push_back(label);
    labelled_spans_.push_back(line);
    cursor = std::max(cursor, line.end_s);
  }
  if (!lines.empty() && cursor < t1) add_band(cursor, t1, turn_color, tr("turns"), !turn_named);

  const QPen heading_pen(QColor(30, 30, 30), 1.5);
  const std::vector<QList<QPointF>> segments = SplitAtSeam(Decimate(data_.time_s, heading, 4000));
  for (std::size_t s = 0; s < std::max<std::size_t>(1, segments.size()); ++s) {
    auto* series = new QLineSeries();
    series->setName(tr("heading"));
    series->setPen(heading_pen);
    if (s < segments.size()) series->replace(segments[s]);
    c->addSeries(series);
    series->attachAxis(axis_time_);
    series->attachAxis(axis_heading_);
    if (s > 0) c->legend()->markers(series).front()->setVisible(false);
    heading_series_.push_back(series);
  }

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
  PlaceBandLabels();
}

void HeadingChart::PlaceBandLabels() {
  if (heading_series_.empty() || axis_heading_ == nullptr) return;
  QChart* c = chart();
  const QRectF plot = c->plotArea();
  for (std::size_t i = 0; i < band_labels_.size(); ++i) {
    QGraphicsSimpleTextItem* label = band_labels_[i];
    const LineSpan& span = labelled_spans_[i];
    QLineSeries* reference = heading_series_.front();
    const double top = axis_heading_->max();
    const double left = c->mapToPosition(QPointF(span.begin_s, top), reference).x();
    const double right = c->mapToPosition(QPointF(span.end_s, top), reference).x();
    const double width = right - left - 2.0;
    const QFontMetrics metrics(label->font());
    QString text = tr("line %1").arg(span.line_id);
    if (metrics.horizontalAdvance(text) > width) text = QString::number(span.line_id);
    label->setText(text);
    label->setVisible(metrics.horizontalAdvance(text) <= width);
    label->setPos(0.5 * (left + right) - 0.5 * metrics.horizontalAdvance(text), plot.top() + 2.0);
  }
}

void HeadingChart::mousePressEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton && !data_.lines.empty() && !heading_series_.empty()) {
    const QPointF value = chart()->mapToValue(event->position(), heading_series_.front());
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
