#include "ui/charts/profile_view.h"

#include <QChart>
#include <QChartView>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLegend>
#include <QLineSeries>
#include <QPainter>
#include <QPushButton>
#include <QScatterSeries>
#include <QVBoxLayout>
#include <QValueAxis>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "ui/view3d/cloud_view.h"

namespace boresight::ui {

namespace {

QDoubleSpinBox* CoordinateBox(QWidget* parent, double range, const QString& suffix) {
  auto* box = new QDoubleSpinBox(parent);
  box->setRange(-range, range);
  box->setDecimals(2);
  box->setSingleStep(1.0);
  box->setSuffix(suffix);
  box->setKeyboardTracking(false);
  return box;
}

}  // namespace

QString ProfilePairsText(const Profile* initial, const Profile* calibrated) {
  if (initial == nullptr) return QObject::tr("not computed");
  if (initial->points_in_slice == 0) return QObject::tr("no points in the slice");
  if (initial->pairs.empty()) return QObject::tr("no two lines side by side in the slice");
  auto cm = [](double m) {
    return QStringLiteral("%1%2").arg(m >= 0 ? "+" : "").arg(m * 100, 0, 'f', 1);
  };
  QStringList parts;
  for (const ProfileLinePair& p : initial->pairs) {
    QString text = QObject::tr("%1–%2: %3").arg(p.line_a).arg(p.line_b).arg(cm(p.median_dz_m));
    if (calibrated != nullptr) {
      const auto it = std::find_if(
          calibrated->pairs.begin(), calibrated->pairs.end(),
          [&](const ProfileLinePair& q) { return q.line_a == p.line_a && q.line_b == p.line_b; });
      text += QStringLiteral(" → %1").arg(it != calibrated->pairs.end() ? cm(it->median_dz_m)
                                                                        : QStringLiteral("–"));
    }
    parts << text + QObject::tr(" cm");
  }
  return parts.join(QStringLiteral("; "));
}

ProfileView::ProfileView(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  auto* grid = new QGridLayout();
  const QString m = tr(" m");
  a_east_ = CoordinateBox(this, 1e5, m);  // the local frame is centred on the flight
  a_north_ = CoordinateBox(this, 1e5, m);
  b_east_ = CoordinateBox(this, 1e5, m);
  b_north_ = CoordinateBox(this, 1e5, m);
  width_ = CoordinateBox(this, 0, m);
  width_->setRange(0.1, 50.0);
  width_->setSingleStep(0.5);
  width_->setValue(2.0);
  grid->addWidget(new QLabel(tr("A east, north"), this), 0, 0);
  grid->addWidget(a_east_, 0, 1);
  grid->addWidget(a_north_, 0, 2);
  grid->addWidget(new QLabel(tr("B east, north"), this), 1, 0);
  grid->addWidget(b_east_, 1, 1);
  grid->addWidget(b_north_, 1, 2);
  grid->addWidget(new QLabel(tr("Width"), this), 2, 0);
  grid->addWidget(width_, 2, 1);
  pick_ = new QPushButton(tr("Pick A, B in 3D view"), this);
  pick_->setCheckable(true);
  pick_->setToolTip(
      tr("Click two points of the cloud in the 3D view: the section runs from "
         "the first to the second (local east/north of the flight)."));
  grid->addWidget(pick_, 2, 2);
  grid->addWidget(new QLabel(tr("Show"), this), 3, 0);
  shown_ = new QComboBox(this);
  shown_->addItem(tr("points by line"));
  shown_->addItem(tr("line-pair distances"));
  shown_->setToolTip(
      tr("Line-pair distances: per along-track bin, the median height of the "
         "later line's points minus the earlier one's, cm."));
  grid->addWidget(shown_, 3, 1);
  grid->setColumnStretch(3, 1);
  layout->addLayout(grid);
  summary_ = new QLabel(this);
  summary_->setWordWrap(true);
  layout->addWidget(summary_);
  auto* charts = new QVBoxLayout();  // one above the other: a profile is wide
  for (QChartView** view : {&before_view_, &after_view_}) {
    auto* chart = new QChart();
    chart->legend()->setAlignment(Qt::AlignBottom);
    chart->setMargins(QMargins(4, 4, 4, 4));
    *view = new QChartView(chart, this);
    (*view)->setMinimumSize(220, 150);
    charts->addWidget(*view, 1);
  }
  layout->addLayout(charts, 1);

  for (QDoubleSpinBox* box : {a_east_, a_north_, b_east_, b_north_, width_}) {
    connect(box, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this] { EmitSection(); });
  }
  connect(shown_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int index) {
    distances_ = index == 1;
    Redraw();
  });
  connect(pick_, &QPushButton::toggled, this, [this](bool on) {
    picked_ = on ? 0 : -1;
    pick_->setText(on ? tr("Click A in the 3D view…") : tr("Pick A, B in 3D view"));
  });
  SetProfiles(nullptr, nullptr);
}

void ProfileView::SetSection(const ProfileSection& section) {
  const double values[] = {section.a_m.x(), section.a_m.y(), section.b_m.x(), section.b_m.y(),
                           section.width_m};
  QDoubleSpinBox* boxes[] = {a_east_, a_north_, b_east_, b_north_, width_};
  for (int i = 0; i < 5; ++i) {
    const QSignalBlocker block(boxes[i]);
    boxes[i]->setValue(values[i]);
  }
}

ProfileSection ProfileView::section() const {
  ProfileSection s;
  s.a_m = Eigen::Vector2d(a_east_->value(), a_north_->value());
  s.b_m = Eigen::Vector2d(b_east_->value(), b_north_->value());
  s.width_m = width_->value();
  return s;
}

void ProfileView::ApplySection(const ProfileSection& section) {
  SetSection(section);
  if (section.Valid()) emit sectionEdited(section);  // exactly, not as the boxes round it
}

void ProfileView::EmitSection() {
  const ProfileSection s = section();
  if (s.Valid()) emit sectionEdited(s);
}

void ProfileView::StartPicking() { pick_->setChecked(true); }

void ProfileView::AddPickedPoint(const Eigen::Vector2d& plan_m) {
  if (picked_ < 0) return;
  if (picked_ == 0) {
    picked_a_ = plan_m;
    picked_ = 1;
    pick_->setText(tr("Click B in the 3D view…"));
    return;
  }
  ProfileSection s = section();
  s.a_m = picked_a_;
  s.b_m = plan_m;
  pick_->setChecked(false);
  if (!s.Valid()) return;  // the same point twice
  SetSection(s);
  emit sectionEdited(s);
}

void ProfileView::SetProfiles(std::shared_ptr<const Profile> initial,
                              std::shared_ptr<const Profile> calibrated) {
  initial_ = std::move(initial);
  calibrated_ = std::move(calibrated);
  Redraw();
}

void ProfileView::ShowDistances(bool distances) { shown_->setCurrentIndex(distances ? 1 : 0); }

void ProfileView::Redraw() {
  // Both charts on the same axes.
  double y_min = std::numeric_limits<double>::infinity(), y_max = -y_min;
  double length = 1.0;
  for (const Profile* p : {initial_.get(), calibrated_.get()}) {
    if (p == nullptr) continue;
    length = std::max(length, p->section.LengthM());
    for (const ProfilePoint& q : p->points) {
      if (distances_) break;
      y_min = std::min(y_min, static_cast<double>(q.height_m));
      y_max = std::max(y_max, static_cast<double>(q.height_m));
    }
    for (const ProfileBinDifference& b : p->bins) {
      if (!distances_) break;
      y_min = std::min(y_min, b.dz_m * 100.0);
      y_max = std::max(y_max, b.dz_m * 100.0);
    }
  }
  if (!(y_max >= y_min)) y_min = 0.0, y_max = 1.0;
  const double pad = std::max(distances_ ? 1.0 : 0.2, 0.05 * (y_max - y_min));
  Fill(before_view_->chart(), initial_.get(), tr("Initial extrinsics"), y_min - pad, y_max + pad,
       length);
  Fill(after_view_->chart(), calibrated_.get(),
       calibrated_ ? tr("Calibrated extrinsics") : tr("Calibrated extrinsics (no calibration yet)"),
       y_min - pad, y_max + pad, length);
  QString text;
  if (initial_) {
    text = tr("%1 points in the slice (%2 m × %3 m). Median distance between the lines' "
              "surfaces (per %4 m bin, later line minus earlier), %5: %6.")
               .arg(initial_->points_in_slice)
               .arg(initial_->section.LengthM(), 0, 'f', 1)
               .arg(initial_->section.width_m, 0, 'g', 3)
               .arg(ProfileOptions().bin_m, 0, 'g', 3)
               .arg(calibrated_ ? tr("before → after") : tr("before"))
               .arg(ProfilePairsText(initial_.get(), calibrated_.get()));
  } else {
    text = tr("Set a section (A, B and width), or pick its ends in the 3D view.");
  }
  summary_->setText(text);
}

void ProfileView::Fill(QChart* chart, const Profile* profile, const QString& title, double y_min,
                       double y_max, double length_m) {
  chart->removeAllSeries();
  for (QAbstractAxis* axis : chart->axes()) {
    chart->removeAxis(axis);
    delete axis;
  }
  chart->setTitle(title);
  auto* x = new QValueAxis();
  x->setTitleText(tr("along A→B (m)"));
  x->setRange(0.0, length_m);
  auto* y = new QValueAxis();
  y->setTitleText(distances_ ? tr("distance (cm)") : tr("height (m)"));
  y->setRange(y_min, y_max);
  chart->addAxis(x, Qt::AlignBottom);
  chart->addAxis(y, Qt::AlignLeft);
  if (profile == nullptr) return;
  if (distances_) {
    std::map<std::pair<int, int>, QList<QPointF>> by_pair;
    for (const ProfileBinDifference& b : profile->bins) {
      by_pair[{b.line_a, b.line_b}].append(QPointF(b.along_m, b.dz_m * 100.0));
    }
    int k = 0;
    for (const auto& [pair, points] : by_pair) {
      auto* series = new QLineSeries();
      series->setName(QStringLiteral("%1–%2").arg(pair.first).arg(pair.second));
      unsigned char rgb[3];
      CategoryColor(k++, rgb);
      series->setPen(QPen(QColor(rgb[0], rgb[1], rgb[2]), 1.5));
      series->setPointsVisible(true);
      series->replace(points);
      chart->addSeries(series);
      series->attachAxis(x);
      series->attachAxis(y);
    }
    return;
  }
  std::map<int, QList<QPointF>> by_line;
  for (const ProfilePoint& p : profile->points) {
    by_line[p.line_id].append(QPointF(p.along_m, p.height_m));
  }
  for (const auto& [line, points] : by_line) {
    auto* series = new QScatterSeries();
    series->setName(tr("L%1").arg(line));
    unsigned char rgb[3];
    CategoryColor(line, rgb);
    series->setColor(QColor(rgb[0], rgb[1], rgb[2]));
    series->setBorderColor(Qt::transparent);
    series->setMarkerSize(3.0);
    series->replace(points);
    chart->addSeries(series);
    series->attachAxis(x);
    series->attachAxis(y);
  }
}

int ProfileView::drawn_points(bool calibrated) const {
  int n = 0;
  for (QAbstractSeries* s : chart_view(calibrated)->chart()->series()) {
    n += static_cast<QXYSeries*>(s)->count();
  }
  return n;
}

QString ProfileView::summary_text() const { return summary_->text(); }

QImage ProfileView::Picture() const {
  const QImage left = before_view_->grab().toImage();
  const QImage right = after_view_->grab().toImage();
  QImage out(std::max(left.width(), right.width()), left.height() + right.height(),
             QImage::Format_RGB32);
  out.fill(Qt::white);
  QPainter painter(&out);
  painter.drawImage(0, 0, left);
  painter.drawImage(0, left.height(), right);
  return out;
}

}  // namespace boresight::ui
