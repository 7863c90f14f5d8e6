#include "ui/panels/results_panel.h"

#include <QHeaderView>
#include <QLabel>
#include <QTableWidget>
#include <QTextBrowser>
#include <QVBoxLayout>
#include <cmath>

namespace boresight::ui {

namespace {

// Rows: the six extrinsics, then the LiDAR time offset (shown in ms).
constexpr int kRows = kSolverParameterCount;
const char* kNames[kRows] = {"roll",    "pitch",   "yaw",        "lever x",
                             "lever y", "lever z", "time offset"};
const char* kRowNames[kRows] = {"roll (deg)",  "pitch (deg)", "yaw (deg)",       "lever x (m)",
                                "lever y (m)", "lever z (m)", "time offset (ms)"};

// Row i's initial and calibrated values, in the row's unit.
double InitialOf(const CalibrationResult& r, int i) {
  return i == kTimeOffsetIndex ? r.initial_lidar_time_offset_s * 1000.0 : r.initial[i];
}
double EstimateOf(const CalibrationResult& r, int i) {
  return i == kTimeOffsetIndex ? r.lidar_time_offset_s * 1000.0 : r.estimate[i];
}
double SigmaOf(const CalibrationResult& r, int i) {
  if (i == kTimeOffsetIndex && !r.solve.time_offset_estimated) return 0.0;
  const double s = r.solve.Sigma()[i];
  return i == kTimeOffsetIndex ? s * 1000.0 : s;
}

// The information floor of row i (the best 1 sigma the flight could give), in the row's unit;
// NaN when not computed or the parameter is fixed.
double FloorOf(const CalibrationResult& r, int i) {
  if (!r.information_floor.computed) return std::nan("");
  if (i == kTimeOffsetIndex && !r.solve.time_offset_estimated) return std::nan("");
  const double s = r.information_floor.sigma(i);
  return i == kTimeOffsetIndex ? s * 1000.0 : s;
}

QString FloorText(int i, double floor) {
  if (std::isnan(floor)) return QStringLiteral("–");
  if (!std::isfinite(floor)) return QStringLiteral("∞");
  return QString::number(floor, 'f', i == kTimeOffsetIndex ? 5 : 6);
}

QString TableSigma(int i, double sigma) {
  if (!std::isfinite(sigma)) return QStringLiteral("∞");
  return QStringLiteral("± ") + FormatValue(i, sigma);
}

QString Sigma(int i, double sigma) {
  if (!std::isfinite(sigma)) return QStringLiteral("∞");
  return QStringLiteral("± ") + FormatParameter(i, sigma);
}

QString Verdict(const ParameterVerdict& v) {
  return v.determined ? QObject::tr("determined") : QObject::tr("NOT determined");
}

}  // namespace

QString FormatParameter(int i, double value) {
  if (i == kTimeOffsetIndex) return QStringLiteral("%1 ms").arg(value, 0, 'f', 3);
  return i < 3 ? QStringLiteral("%1 deg").arg(value, 0, 'f', 4)
               : QStringLiteral("%1 m").arg(value, 0, 'f', 4);
}

QString FormatValue(int i, double value) {
  return QString::number(value, 'f', i == kTimeOffsetIndex ? 3 : 4);
}

QString ResultTableHtml(const CalibrationResult& result) {
  QString html = QStringLiteral(
      "<table border='1' cellspacing='0' cellpadding='4'><tr><th>parameter</th><th>initial</th>"
      "<th>calibrated</th><th>1&sigma;</th><th>floor 1&sigma;</th><th>verdict</th>"
      "<th>advice</th></tr>");
  for (int i = 0; i < kRows; ++i) {
    const ParameterVerdict& v = result.solve.observability.parameters[i];
    const bool held = i == kTimeOffsetIndex && !result.solve.time_offset_estimated;
    html += QStringLiteral(
                "<tr><td>%1</td><td>%2</td><td><b>%3</b></td><td>%4</td><td>%5</td>"
                "<td>%6</td><td>%7</td></tr>")
                .arg(QString::fromLatin1(kNames[i]), FormatParameter(i, InitialOf(result, i)),
                     FormatParameter(i, EstimateOf(result, i)), Sigma(i, SigmaOf(result, i)),
                     FloorText(i, FloorOf(result, i)), held ? QObject::tr("held") : Verdict(v),
                     QString::fromStdString(v.advice + v.trajectory_note).toHtmlEscaped());
  }
  html += QStringLiteral("</table>");
  return html;
}

QString QualityHtml(const CalibrationResult& result) {
  const SolverResult& s = result.solve;
  QString html;
  html += QStringLiteral("<p><b>%1</b></p>")
              .arg(QString::fromStdString(result.message).toHtmlEscaped());
  html += QStringLiteral("<ul>");
  html += QStringLiteral("<li>point-to-plane RMS: %1 cm before, %2 cm after</li>")
              .arg(s.residuals_before.rms_m * 100, 0, 'f', 2)
              .arg(s.residuals_after.rms_m * 100, 0, 'f', 2);
  html += QStringLiteral(
              "<li>a-posteriori &sigma;<sub>0</sub>: %1 cm; %2 points in %3 plane "
              "groups</li>")
              .arg(s.sigma0_m * 100, 0, 'f', 2)
              .arg(static_cast<qulonglong>(s.point_count))
              .arg(static_cast<qulonglong>(s.group_count));
  if (s.outliers_rejected > 0) {
    html += QStringLiteral(
                "<li>%1 points farther than %2 cm from their plane left out (other surfaces, "
                "edges)</li>")
                .arg(static_cast<qulonglong>(s.outliers_rejected))
                .arg(s.outlier_limit_m * 100, 0, 'f', 1);
  }
  html += QStringLiteral(
              "<li>%1 outer rounds, %2 solver iterations in the last; condition "
              "number %3</li>")
              .arg(result.history.size())
              .arg(s.iterations.size())
              .arg(s.observability.condition_number, 0, 'g', 3);
  if (!result.lidar_clock_check.empty()) {
    html += QStringLiteral("<li>LiDAR clock: %1</li>")
                .arg(QString::fromStdString(result.lidar_clock_check).toHtmlEscaped());
  }
  html += QStringLiteral("</ul>");
  if (!result.line_pairs.empty()) {
    html += QStringLiteral(
        "<table border='1' cellspacing='0' cellpadding='3'><tr><th>lines</th><th>shared "
        "planes</th><th>separation before</th><th>after</th></tr>");
    for (const LinePairSeparation& p : result.line_pairs) {
      html += QStringLiteral("<tr><td>%1 / %2</td><td>%3</td><td>%4 cm</td><td>%5 cm</td></tr>")
                  .arg(p.line_a)
                  .arg(p.line_b)
                  .arg(p.shared_groups)
                  .arg(p.mean_before_m * 100, 0, 'f', 2)
                  .arg(p.mean_after_m * 100, 0, 'f', 2);
    }
    html += QStringLiteral("</table><p><small>%1</small></p>")
                .arg(QString::fromUtf8(kLinePairSeparationDefinition).toHtmlEscaped());
  }
  if (result.options.split_test) {
    html += QStringLiteral("<p%1>%2</p>")
                .arg(result.split_test.Agrees() ? QString() : QStringLiteral(" style='color:#b00'"))
                .arg(QString::fromStdString(result.split_test.Summary()).toHtmlEscaped());
  }
  const std::string observability = s.observability.Summary();
  if (!observability.empty()) {
    html += QStringLiteral("<p>%1</p>")
                .arg(QString::fromStdString(observability).toHtmlEscaped().replace("\n", "<br>"));
  }
  return html;
}

ResultsPanel::ResultsPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  headline_ = new QLabel(tr("No calibration yet: open a flight, then press Run."), this);
  headline_->setWordWrap(true);
  layout->addWidget(headline_);
  table_ = new QTableWidget(kRows, kColumnCount, this);
  table_->setHorizontalHeaderLabels({tr("parameter"), tr("initial"), tr("calibrated"), tr("1σ"),
                                     tr("floor 1σ"), tr("change"), tr("determined")});
  table_->horizontalHeaderItem(kFloor)->setToolTip(
      tr("The information floor: the best 1σ this flight could give (Cramér-Rao bound of all "
         "points on the planes, with range and per-record INS noise). A 1σ far above it: the "
         "processing loses information; close to it: only another flight does better."));
  table_->verticalHeader()->setVisible(false);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->horizontalHeader()->setStretchLastSection(true);
  for (int i = 0; i < kRows; ++i) table_->setItem(i, kName, new QTableWidgetItem(tr(kRowNames[i])));
  layout->addWidget(table_, 2);
  details_ = new QTextBrowser(this);
  layout->addWidget(details_, 3);
}

void ResultsPanel::Clear() {
  headline_->setText(tr("No calibration yet: open a flight, then press Run."));
  for (int i = 0; i < kRows; ++i) {
    for (int c = kInitial; c < kColumnCount; ++c) table_->setItem(i, c, new QTableWidgetItem());
  }
  details_->clear();
}

void ResultsPanel::SetResult(const CalibrationResult& result) {
  // The solver's own report is in the details; the headline says what the user needs.
  QStringList undetermined;
  const int rows = result.solve.time_offset_estimated ? kRows : 6;
  for (int i = 0; i < rows; ++i) {
    if (!result.solve.observability.parameters[i].determined) undetermined << tr(kNames[i]);
  }
  if (result.usable) {
    headline_->setText(
        undetermined.isEmpty()
            ? (rows == kRows
                   ? tr("Calibration usable: all six parameters and the time offset determined.")
                   : tr("Calibration usable: all six parameters determined."))
            : tr("Calibration usable: %1 of %2 parameters determined; %3 NOT determined by "
                 "this flight (see the advice below).")
                  .arg(rows - undetermined.size())
                  .arg(rows)
                  .arg(undetermined.join(", ")));
  } else {
    headline_->setText(
        tr("Calibration NOT usable: %1").arg(QString::fromStdString(result.message)));
  }
  for (int i = 0; i < kRows; ++i) {
    const ParameterVerdict& v = result.solve.observability.parameters[i];
    const bool held = i == kTimeOffsetIndex && !result.solve.time_offset_estimated;
    table_->setItem(i, kInitial, new QTableWidgetItem(FormatValue(i, InitialOf(result, i))));
    auto* estimate = new QTableWidgetItem(FormatValue(i, EstimateOf(result, i)));
    QFont bold = estimate->font();
    bold.setBold(true);
    estimate->setFont(bold);
    table_->setItem(i, kEstimate, estimate);
    table_->setItem(i, kSigma, new QTableWidgetItem(TableSigma(i, SigmaOf(result, i))));
    table_->setItem(i, kFloor, new QTableWidgetItem(FloorText(i, FloorOf(result, i))));
    table_->setItem(
        i, kChange,
        new QTableWidgetItem(FormatValue(i, EstimateOf(result, i) - InitialOf(result, i))));
    auto* verdict = new QTableWidgetItem(held ? tr("held") : v.determined ? tr("yes") : tr("NO"));
    verdict->setToolTip(QString::fromStdString(v.advice + v.trajectory_note));
    verdict->setForeground(v.determined ? QColor(30, 130, 50) : QColor(200, 60, 40));
    table_->setItem(i, kVerdict, verdict);
  }
  // The quality figures end with the advice for every parameter not determined.
  const QString html = QualityHtml(result);
  details_->setHtml(html);
}

QString ResultsPanel::CellText(int row, int column) const {
  const QTableWidgetItem* item = table_->item(row, column);
  return item ? item->text() : QString();
}

QString ResultsPanel::summary_text() const { return headline_->text(); }

QString ResultsPanel::details_text() const { return details_->toPlainText(); }

}  // namespace boresight::ui
