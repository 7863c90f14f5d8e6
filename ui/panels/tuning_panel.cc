#include "ui/panels/tuning_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLocale>
#include <QPushButton>
#include <QSignalBlocker>
#include <QVBoxLayout>

#include "ui/panels/slider_spin.h"

namespace boresight::ui {

namespace {
const SacMethod kMethods[] = {SacMethod::kRansac,  SacMethod::kLmeds, SacMethod::kMsac,
                              SacMethod::kRransac, SacMethod::kRmsac, SacMethod::kMlesac,
                              SacMethod::kProsac};

// The option's description, key, unit and default from the core's table
// (PipelineOptionDocOf), then `behaviour`: what the widget itself does, if anything.
QString OptionToolTip(const std::string& key, const QString& behaviour = QString()) {
  const PipelineOptionDoc doc = PipelineOptionDocOf(key);
  QString tip = QStringLiteral("<p>%1</p><p><code>%2</code> (%3, default %4)</p>")
                    .arg(QString::fromStdString(doc.description).toHtmlEscaped(),
                         QString::fromStdString(doc.key).toHtmlEscaped(),
                         QString::fromStdString(doc.unit).toHtmlEscaped(),
                         QString::fromStdString(doc.default_value).toHtmlEscaped());
  if (!behaviour.isEmpty()) tip += QStringLiteral("<p>%1</p>").arg(behaviour.toHtmlEscaped());
  return tip;
}
}  // namespace

TuningPanel::TuningPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);

  auto* detection = new QGroupBox(tr("Plane detection"), this);
  auto* detection_layout = new QVBoxLayout(detection);
  auto* method_row = new QHBoxLayout();
  auto* method_label = new QLabel(tr("Estimator"), detection);
  method_label->setMinimumWidth(110);
  method_row->addWidget(method_label);
  method_ = new QComboBox(detection);
  for (SacMethod m : kMethods) method_->addItem(QString::fromLatin1(ToString(m)), int(m));
  method_row->addWidget(method_, 1);
  detection_layout->addLayout(method_row);
  distance_threshold_ = new SliderSpin(tr("Distance threshold"), "m", 0.01, 0.5, 3, detection);
  iterations_ = new SliderSpin(tr("Iterations"), "", 10, 5000, 0, detection);
  min_points_ = new SliderSpin(tr("Minimum points"), "", 5, 2000, 0, detection);
  voxel_size_ = new SliderSpin(tr("Voxel size"), "m", 0.0, 1.0, 2, detection);
  beam_groups_ = new SliderSpin(tr("Beam groups"), "", 1, 16, 0, detection);
  const std::pair<QWidget*, std::string> option_widgets[] = {
      {method_, "planes.method"},
      {distance_threshold_, "planes.distance_threshold_m"},
      {iterations_, "planes.max_iterations"},
      {min_points_, "planes.min_points"},
      {voxel_size_, "planes.voxel_size_m"},
      {beam_groups_, "beam_groups"}};
  for (const auto& [widget, key] : option_widgets) {
    widget->setToolTip(OptionToolTip(key));
    option_widgets_[key] = widget;
  }
  beam_groups_->setToolTip(OptionToolTip(
      "beam_groups", tr("The first round detects planes per group of adjacent beams of each "
                        "line, so that wrong extrinsics do not blur them. 1 = whole lines.")));
  for (SliderSpin* s : {distance_threshold_, iterations_, min_points_, voxel_size_, beam_groups_}) {
    detection_layout->addWidget(s);
    connect(s, &SliderSpin::valueChanged, this, &TuningPanel::optionsEdited);
  }
  connect(method_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          &TuningPanel::optionsEdited);
  first_round_ = new QLabel(detection);
  first_round_->setWordWrap(true);
  detection_layout->addWidget(first_round_);
  layout->addWidget(detection);

  auto* association = new QGroupBox(tr("Association across lines"), this);
  auto* association_layout = new QVBoxLayout(association);
  normal_angle_ = new SliderSpin(tr("Normal angle"), "deg", 0.2, 20.0, 1, association);
  plane_distance_ = new SliderSpin(tr("Plane distance"), "m", 0.02, 3.0, 2, association);
  extent_margin_ = new SliderSpin(tr("Extent margin"), "m", 0.0, 10.0, 1, association);
  const std::pair<QWidget*, std::string> association_widgets[] = {
      {normal_angle_, "association.max_normal_angle_deg"},
      {plane_distance_, "association.max_distance_m"},
      {extent_margin_, "association.extent_margin_m"}};
  for (const auto& [widget, key] : association_widgets) {
    widget->setToolTip(
        OptionToolTip(key, tr("Detect planes shows the first round: this threshold times "
                              "initial_association_factor.")));
    option_widgets_[key] = widget;
  }
  for (SliderSpin* s : {normal_angle_, plane_distance_, extent_margin_}) {
    association_layout->addWidget(s);
    connect(s, &SliderSpin::valueChanged, this, &TuningPanel::optionsEdited);
  }
  layout->addWidget(association);

  auto* extrinsics = new QGroupBox(tr("Initial extrinsics (body_from_lidar)"), this);
  extrinsics_box_ = extrinsics;
  auto* extrinsics_layout = new QVBoxLayout(extrinsics);
  const char* names[6] = {"Roll", "Pitch", "Yaw", "Lever x", "Lever y", "Lever z"};
  for (int i = 0; i < 6; ++i) {
    const bool angle = i < 3;
    extrinsic_sliders_[i] =
        new SliderSpin(tr(names[i]), angle ? "deg" : "m", -1, 1, angle ? 3 : 3, extrinsics);
    extrinsics_layout->addWidget(extrinsic_sliders_[i]);
    connect(extrinsic_sliders_[i], &SliderSpin::valueChanged, this,
            [this] { emit extrinsicsEdited(this->extrinsics()); });
  }
  auto* buttons = new QHBoxLayout();
  auto* reset = new QPushButton(tr("Reset to manifest"), extrinsics);
  connect(reset, &QPushButton::clicked, this, &TuningPanel::resetExtrinsicsRequested);
  buttons->addWidget(reset);
  buttons->addStretch(1);
  extrinsics_layout->addLayout(buttons);
  timing_ = new QLabel(extrinsics);
  timing_->setObjectName("georeferenceTiming");
  // Wrapped, so that a long line never widens the panel past its sliders.
  timing_->setWordWrap(true);
  extrinsics_layout->addWidget(timing_);
  layout->addWidget(extrinsics);

  auto* detect_row = new QHBoxLayout();
  detect_button_ = new QPushButton(tr("Detect planes"), this);
  detect_button_->setToolTip(
      tr("Re-georeference every line with these extrinsics, detect its "
         "planes and associate them across lines."));
  connect(detect_button_, &QPushButton::clicked, this, &TuningPanel::detectRequested);
  detect_row->addWidget(detect_button_);
  auto_detect_ = new QCheckBox(tr("after a pause"), this);
  auto_detect_->setChecked(true);
  auto_detect_->setToolTip(tr("Detect again one second after the last change."));
  connect(auto_detect_, &QCheckBox::toggled, this, &TuningPanel::autoDetectToggled);
  detect_row->addWidget(auto_detect_);
  detect_row->addStretch(1);
  layout->addLayout(detect_row);
  layout->addStretch(1);
}

void TuningPanel::SetValues(const PipelineOptions& options, const Extrinsics& initial,
                            const Extrinsics& reference) {
  {
    const QSignalBlocker block(method_);
    method_->setCurrentIndex(method_->findData(int(options.planes.method)));
  }
  distance_threshold_->SetValueSilently(options.planes.distance_threshold_m);
  iterations_->SetValueSilently(options.planes.max_iterations);
  min_points_->SetValueSilently(options.planes.min_points);
  voxel_size_->SetValueSilently(options.planes.voxel_size_m);
  beam_groups_->SetValueSilently(options.beam_groups);
  first_round_->setText(
      tr("Detect planes shows the calibration's first round: distance threshold ×%1, "
         "association thresholds ×%2%3.")
          .arg(options.initial_detection_factor, 0, 'g', 3)
          .arg(options.initial_association_factor, 0, 'g', 3)
          .arg(options.beam_groups > 1
                   ? tr(", per beam group while there are no manual plane decisions")
                   : QString()));
  normal_angle_->SetValueSilently(options.association.max_normal_angle_deg);
  plane_distance_->SetValueSilently(options.association.max_distance_m);
  extent_margin_->SetValueSilently(options.association.extent_margin_m);
  for (int i = 0; i < 6; ++i) {
    const double span = i < 3 ? kAngleSpanDeg : kLeverSpanM;
    extrinsic_sliders_[i]->SetRange(reference[i] - span, reference[i] + span);
    extrinsic_sliders_[i]->SetValueSilently(initial[i]);
  }
}

void TuningPanel::ApplyTo(PipelineOptions* options) const {
  options->planes.method = static_cast<SacMethod>(method_->currentData().toInt());
  options->planes.distance_threshold_m = distance_threshold_->value();
  options->planes.max_iterations = static_cast<int>(iterations_->value());
  options->planes.min_points = static_cast<int>(min_points_->value());
  options->planes.voxel_size_m = voxel_size_->value();
  options->beam_groups = static_cast<int>(beam_groups_->value());
  options->association.max_normal_angle_deg = normal_angle_->value();
  options->association.max_distance_m = plane_distance_->value();
  options->association.extent_margin_m = extent_margin_->value();
}

QWidget* TuningPanel::option_widget(const std::string& key) const {
  const auto it = option_widgets_.find(key);
  return it == option_widgets_.end() ? nullptr : it->second;
}

Extrinsics TuningPanel::extrinsics() const {
  Extrinsics e;
  for (int i = 0; i < 6; ++i) e[i] = extrinsic_sliders_[i]->value();
  return e;
}

bool TuningPanel::auto_detect() const { return auto_detect_->isChecked(); }

void TuningPanel::SetRedrawTime(double georeference_ms, double draw_ms, std::size_t points,
                                std::size_t display_points, bool preview) {
  const QLocale locale;
  const QString cost = tr("%1 ms (georeferencing %2 + drawing %3)")
                           .arg(georeference_ms + draw_ms, 0, 'f', 0)
                           .arg(georeference_ms, 0, 'f', 0)
                           .arg(draw_ms, 0, 'f', 0);
  if (preview) {
    timing_->setText(tr("moving: %1 of %2 points in %3; all once the slider rests")
                         .arg(locale.toString(static_cast<qulonglong>(points)),
                              locale.toString(static_cast<qulonglong>(display_points)), cost));
  } else {
    timing_->setText(
        tr("moved %1 points in %2").arg(locale.toString(static_cast<qulonglong>(points)), cost));
  }
}

QString TuningPanel::redraw_time_text() const { return timing_->text(); }

void TuningPanel::SetState(bool has_flight, bool busy) {
  detect_button_->setEnabled(has_flight && !busy);
  extrinsics_box_->setEnabled(has_flight);
  extrinsics_box_->setToolTip(has_flight ? QString() : tr("Open a flight to tune its extrinsics."));
}

}  // namespace boresight::ui
