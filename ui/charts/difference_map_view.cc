#include "ui/charts/difference_map_view.h"

#include <QChart>
#include <QChartView>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QLabel>
#include <QLineSeries>
#include <QPainter>
#include <QVBoxLayout>
#include <QValueAxis>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace boresight::ui {

namespace {

// Diverging blue - white - red for t in [-1, 1].
QColor Diverging(double t) {
  t = std::clamp(t, -1.0, 1.0);
  const QColor low(33, 102, 172), mid(247, 247, 247), high(178, 24, 43);
  const QColor& end = t < 0 ? low : high;
  const double a = std::abs(t);
  return QColor(static_cast<int>(mid.red() + a * (end.red() - mid.red())),
                static_cast<int>(mid.green() + a * (end.green() - mid.green())),
                static_cast<int>(mid.blue() + a * (end.blue() - mid.blue())));
}

bool Selected(const CellDifference& c, int line_a, int line_b) {
  return line_a < 0 || (c.line_a == line_a && c.line_b == line_b);
}

constexpr int kHistogramBins = 40;

}  // namespace

double DifferenceScaleM(const StripDifferenceMap* map) {
  double p95 = 0.01;
  if (map != nullptr && !map->cells.empty()) {
    std::vector<double> a;
    a.reserve(map->cells.size());
    for (const CellDifference& c : map->cells) a.push_back(std::abs(c.dz_m));
    const std::size_t k = std::min(a.size() - 1, static_cast<std::size_t>(0.95 * a.size()));
    std::nth_element(a.begin(), a.begin() + k, a.end());
    p95 = std::max(p95, a[k]);
  }
  const double decade = std::pow(10.0, std::floor(std::log10(p95)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * decade >= p95 - 1e-12) return m * decade;
  }
  return 10.0 * decade;
}

QString DifferenceSummary(const StripDifferenceMap* map) {
  if (map == nullptr) return QObject::tr("not computed");
  if (map->cells.empty()) return QObject::tr("no overlapping planar cells");
  return QObject::tr("RMS %1 cm (mean %2 cm) over %3 cells")
      .arg(map->rms_m * 100, 0, 'f', 2)
      .arg(map->mean_m * 100, 0, 'f', 2)
      .arg(map->cells.size());
}

QImage RenderDifferenceMap(const StripDifferenceMap& map, int line_a, int line_b,
                           double half_range_m, const QString& title, int target_px) {
  int min_x = std::numeric_limits<int>::max(), max_x = std::numeric_limits<int>::min();
  int min_y = min_x, max_y = max_x;
  for (const CellDifference& c : map.cells) {
    min_x = std::min(min_x, c.ix);
    max_x = std::max(max_x, c.ix);
    min_y = std::min(min_y, c.iy);
    max_y = std::max(max_y, c.iy);
  }
  const bool empty = map.cells.empty();
  const long nx = empty ? 1 : static_cast<long>(max_x) - min_x + 1;
  const long ny = empty ? 1 : static_cast<long>(max_y) - min_y + 1;
  target_px = std::max(100, target_px);
  // Cells per raster pixel (large maps) and pixels per raster pixel (small ones).
  const long shrink = std::max<long>(1, (std::max(nx, ny) + 1999) / 2000);
  const int rx = static_cast<int>((nx + shrink - 1) / shrink);
  const int ry = static_cast<int>((ny + shrink - 1) / shrink);
  std::vector<double> sum(static_cast<std::size_t>(rx) * ry, 0.0);
  std::vector<int> count(sum.size(), 0);
  for (const CellDifference& c : map.cells) {
    if (!Selected(c, line_a, line_b)) continue;
    const int px = static_cast<int>((c.ix - min_x) / shrink);
    const int py = static_cast<int>((max_y - c.iy) / shrink);  // north up
    sum[static_cast<std::size_t>(py) * rx + px] += c.dz_m;
    ++count[static_cast<std::size_t>(py) * rx + px];
  }
  QImage raster(rx, ry, QImage::Format_RGB32);
  raster.fill(QColor(225, 225, 225));
  for (int y = 0; y < ry; ++y) {
    for (int x = 0; x < rx; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * rx + x;
      if (count[i] > 0) raster.setPixelColor(x, y, Diverging(sum[i] / count[i] / half_range_m));
    }
  }
  const int zoom = std::max(1, target_px / std::max(rx, ry));
  raster = raster.scaled(rx * zoom, ry * zoom, Qt::IgnoreAspectRatio, Qt::FastTransformation);

  // Layout: title above, the raster, the colour bar on the right.
  const int margin = 10, title_h = 24, bar_w = 18, bar_labels_w = 64;
  const int bar_h = std::max(120, std::min(raster.height(), 360));
  const int width = margin + raster.width() + margin + bar_w + bar_labels_w;
  const int height = title_h + std::max(raster.height(), bar_h + 20) + 2 * margin;
  QImage out(width, height, QImage::Format_RGB32);
  out.fill(Qt::white);
  QPainter painter(&out);
  painter.setPen(Qt::black);
  QFont font = painter.font();
  font.setPixelSize(13);
  painter.setFont(font);
  painter.drawText(QRect(margin, 4, width - 2 * margin, title_h - 4),
                   Qt::AlignLeft | Qt::AlignVCenter, title);
  painter.drawImage(margin, title_h + margin, raster);
  if (empty) {
    painter.drawText(QRect(margin, title_h + margin, raster.width(), raster.height()),
                     Qt::AlignCenter, QObject::tr("no cells"));
  }
  const int bar_x = margin + raster.width() + margin, bar_y = title_h + margin + 8;
  for (int y = 0; y < bar_h; ++y) {
    painter.setPen(Diverging(1.0 - 2.0 * y / (bar_h - 1)));
    painter.drawLine(bar_x, bar_y + y, bar_x + bar_w - 1, bar_y + y);
  }
  painter.setPen(Qt::black);
  painter.drawRect(bar_x, bar_y, bar_w - 1, bar_h - 1);
  for (int k = 0; k <= 4; ++k) {
    const double value_cm = half_range_m * 100.0 * (1.0 - 0.5 * k);
    const int y = bar_y + (bar_h - 1) * k / 4;
    painter.drawLine(bar_x + bar_w, y, bar_x + bar_w + 4, y);
    painter.drawText(
        bar_x + bar_w + 7, y + 5,
        QStringLiteral("%1%2 cm").arg(value_cm > 0 ? "+" : "").arg(value_cm, 0, 'g', 3));
  }
  painter.drawText(bar_x - 4, bar_y + bar_h + 16,
                   QObject::tr("%1 m cells").arg(map.cell_size_m * shrink, 0, 'g', 3));
  return out;
}

DifferenceMapView::DifferenceMapView(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  auto* bar = new QGridLayout();
  bar->addWidget(new QLabel(tr("Extrinsics"), this), 0, 0);
  shown_ = new QComboBox(this);
  shown_->addItem(tr("initial (before)"));
  shown_->addItem(tr("calibrated (after)"));
  bar->addWidget(shown_, 0, 1);
  bar->addWidget(new QLabel(tr("Cell"), this), 0, 2);
  cell_size_ = new QDoubleSpinBox(this);
  cell_size_->setRange(0.25, 20.0);
  cell_size_->setSingleStep(0.25);
  cell_size_->setDecimals(2);
  cell_size_->setSuffix(tr(" m"));
  cell_size_->setValue(StripDifferenceOptions().cell_size_m);
  cell_size_->setKeyboardTracking(false);
  bar->addWidget(cell_size_, 0, 3);
  bar->addWidget(new QLabel(tr("Lines"), this), 1, 0);
  pairs_ = new QComboBox(this);
  bar->addWidget(pairs_, 1, 1);
  for (QComboBox* combo : {shown_, pairs_}) {
    combo->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
    combo->setMinimumContentsLength(12);
  }
  bar->setColumnStretch(4, 1);
  layout->addLayout(bar);
  summary_ = new QLabel(this);
  summary_->setWordWrap(true);
  summary_->setToolTip(
      tr("Per cell, each line's points fitted with a plane (planar, near-horizontal cells "
         "only); the difference is the later line's surface minus the earlier one's at the "
         "cell centre."));
  layout->addWidget(summary_);
  image_ = new QLabel(this);
  image_->setAlignment(Qt::AlignCenter);
  image_->setMinimumSize(200, 160);
  image_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Ignored);
  layout->addWidget(image_, 3);

  auto* chart = new QChart();
  chart->setTitle(tr("Histogram of the cell differences"));
  histogram_initial_ = new QLineSeries();
  histogram_initial_->setName(tr("initial"));
  histogram_calibrated_ = new QLineSeries();
  histogram_calibrated_->setName(tr("calibrated"));
  histogram_initial_->setPen(QPen(QColor(200, 80, 40), 2));
  histogram_calibrated_->setPen(QPen(QColor(40, 110, 200), 2));
  chart->addSeries(histogram_initial_);
  chart->addSeries(histogram_calibrated_);
  axis_x_ = new QValueAxis();
  axis_x_->setTitleText(tr("difference (cm)"));
  axis_y_ = new QValueAxis();
  axis_y_->setTitleText(tr("cells"));
  axis_y_->setLabelFormat("%d");
  chart->addAxis(axis_x_, Qt::AlignBottom);
  chart->addAxis(axis_y_, Qt::AlignLeft);
  for (QLineSeries* s : {histogram_initial_, histogram_calibrated_}) {
    s->attachAxis(axis_x_);
    s->attachAxis(axis_y_);
  }
  chart->legend()->setAlignment(Qt::AlignBottom);
  histogram_view_ = new QChartView(chart, this);
  histogram_view_->setRenderHint(QPainter::Antialiasing);
  histogram_view_->setMinimumHeight(160);
  layout->addWidget(histogram_view_, 2);

  connect(shown_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this] { Redraw(); });
  connect(pairs_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this] { Redraw(); });
  connect(cell_size_, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
          [this](double v) { emit cellSizeEdited(v); });
  SetMaps(nullptr, nullptr);
}

void DifferenceMapView::SetMaps(std::shared_ptr<const StripDifferenceMap> initial,
                                std::shared_ptr<const StripDifferenceMap> calibrated) {
  initial_ = std::move(initial);
  calibrated_ = std::move(calibrated);
  shown_->model()->setData(shown_->model()->index(1, 0), calibrated_ ? QVariant() : QVariant(0),
                           Qt::UserRole - 1);
  if (!calibrated_ && shown_->currentIndex() == 1) {
    const QSignalBlocker block(shown_);
    shown_->setCurrentIndex(0);
  }
  RebuildPairs();
  Redraw();
}

void DifferenceMapView::ShowCalibrated(bool calibrated) {
  shown_->setCurrentIndex(calibrated && calibrated_ ? 1 : 0);
  Redraw();
}

bool DifferenceMapView::showing_calibrated() const {
  return shown_->currentIndex() == 1 && calibrated_ != nullptr;
}

void DifferenceMapView::SetCellSize(double cell_size_m) {
  const QSignalBlocker block(cell_size_);
  cell_size_->setValue(cell_size_m);
}

const StripDifferenceMap* DifferenceMapView::map(bool calibrated) const {
  return calibrated ? calibrated_.get() : initial_.get();
}

void DifferenceMapView::RebuildPairs() {
  const QVariant current = pairs_->currentData();
  const QSignalBlocker block(pairs_);
  pairs_->clear();
  pairs_->addItem(tr("all line pairs"), QVariant(QPoint(-1, -1)));
  std::set<std::pair<int, int>> pairs;
  for (const StripDifferenceMap* m : {initial_.get(), calibrated_.get()}) {
    if (m == nullptr) continue;
    for (const LinePairDifference& p : m->pairs) pairs.insert({p.line_a, p.line_b});
  }
  for (const auto& [a, b] : pairs) {
    pairs_->addItem(tr("line %1 – line %2").arg(a).arg(b), QVariant(QPoint(a, b)));
  }
  const int index = pairs_->findData(current);
  pairs_->setCurrentIndex(index >= 0 ? index : 0);
}

void DifferenceMapView::SelectedPair(int* line_a, int* line_b) const {
  const QPoint p = pairs_->currentData().toPoint();
  *line_a = p.x();
  *line_b = p.y();
}

std::size_t DifferenceMapView::shown_cell_count() const {
  const StripDifferenceMap* m = map(showing_calibrated());
  if (m == nullptr) return 0;
  int a = -1, b = -1;
  SelectedPair(&a, &b);
  return static_cast<std::size_t>(
      std::count_if(m->cells.begin(), m->cells.end(),
                    [&](const CellDifference& c) { return Selected(c, a, b); }));
}

QString DifferenceMapView::summary_text() const { return summary_->text(); }

QImage DifferenceMapView::MapImage(bool calibrated) const {
  const StripDifferenceMap* m = map(calibrated);
  if (m == nullptr) return QImage();
  int a = -1, b = -1;
  SelectedPair(&a, &b);
  const QString what = calibrated ? tr("calibrated extrinsics") : tr("initial extrinsics");
  const QString lines = a < 0 ? tr("all line pairs") : tr("line %1 – line %2").arg(a).arg(b);
  std::vector<CellDifference> selected;
  for (const CellDifference& c : m->cells) {
    if (Selected(c, a, b)) selected.push_back(c);
  }
  double mean = 0.0, rms = 0.0;
  MeanAndRms(selected, &mean, &rms);
  const QString title = selected.empty()
                            ? tr("%1, %2: no overlapping planar cells").arg(what, lines)
                            : tr("%1, %2: RMS %3 cm over %4 cells")
                                  .arg(what, lines)
                                  .arg(rms * 100, 0, 'f', 2)
                                  .arg(selected.size());
  return RenderDifferenceMap(*m, a, b, DifferenceScaleM(m), title);
}

void DifferenceMapView::Redraw() {
  summary_->setText(
      tr("Height difference between overlapping lines on planar cells — "
         "before: %1; after: %2.")
          .arg(DifferenceSummary(initial_.get()),
               calibrated_ ? DifferenceSummary(calibrated_.get()) : tr("no calibration yet")));
  picture_ = MapImage(showing_calibrated());
  resizeEvent(nullptr);

  // Histograms of the selection on the shared scale, as step outlines.
  int a = -1, b = -1;
  SelectedPair(&a, &b);
  // On the shown map's scale; the other map's values beyond it pile up in the end bins.
  const double half_range = DifferenceScaleM(map(showing_calibrated())) * 2.0;
  double max_count = 1.0;
  for (bool calibrated : {false, true}) {
    QLineSeries* series = calibrated ? histogram_calibrated_ : histogram_initial_;
    const StripDifferenceMap* m = map(calibrated);
    QList<QPointF> points;
    if (m != nullptr) {
      std::vector<CellDifference> selected;
      for (const CellDifference& c : m->cells) {
        if (Selected(c, a, b)) selected.push_back(c);
      }
      const DifferenceHistogram h = HistogramOf(selected, half_range, kHistogramBins);
      for (std::size_t i = 0; i < h.counts.size(); ++i) {
        const double x0 = (h.first_edge_m + i * h.bin_width_m) * 100.0;
        const double x1 = x0 + h.bin_width_m * 100.0;
        points << QPointF(x0, 0) << QPointF(x0, h.counts[i]) << QPointF(x1, h.counts[i])
               << QPointF(x1, 0);
        max_count = std::max(max_count, static_cast<double>(h.counts[i]));
      }
    }
    series->replace(points);
  }
  axis_x_->setRange(-half_range * 100.0, half_range * 100.0);
  axis_y_->setRange(0.0, max_count * 1.05);
  axis_y_->applyNiceNumbers();
}

void DifferenceMapView::resizeEvent(QResizeEvent* event) {
  if (event != nullptr) QWidget::resizeEvent(event);
  if (picture_.isNull()) {
    image_->setPixmap(QPixmap());
    image_->setText(initial_ ? QString()
                             : tr("Open a flight: the map is computed after it loads."));
    return;
  }
  const QSize room = image_->size().boundedTo(picture_.size() * 2);
  image_->setPixmap(
      QPixmap::fromImage(picture_.scaled(room, Qt::KeepAspectRatio, Qt::SmoothTransformation)));
}

}  // namespace boresight::ui
