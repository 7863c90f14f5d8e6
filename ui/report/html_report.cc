#include "ui/report/html_report.h"

#include <QBuffer>
#include <QDateTime>

#include "core/util/atomic_file.h"
#include "core/util/version.h"
#include "ui/panels/results_panel.h"
#include "ui/report/correction_plot.h"

namespace boresight::ui {

namespace {

QString PngDataUri(const QImage& image) {
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  image.save(&buffer, "PNG");
  return QStringLiteral("data:image/png;base64,") + QString::fromLatin1(bytes.toBase64());
}

QString Cell(const QString& text) { return QStringLiteral("<td>%1</td>").arg(text); }
QString Cell(std::size_t value) { return Cell(QString::number(static_cast<qulonglong>(value))); }

// Rounds, flight lines, input files and run times: what the calibration file records too.
QString DetailHtml(const CalibrationResult& result) {
  QString html;
  if (!result.history.empty()) {
    html += QStringLiteral(
        "<h2>Rounds</h2><table border='1' cellspacing='0' cellpadding='3'><tr><th>round</th>"
        "<th>planes detected</th><th>groups</th><th>points</th><th>solver iterations</th>"
        "<th>cost (m&sup2;)</th><th>residual RMS</th><th>median</th><th>max angle change</th>"
        "<th>max lever change</th></tr>");
    for (const OuterIteration& h : result.history) {
      html += QStringLiteral("<tr>") + Cell(static_cast<std::size_t>(h.index + 1)) +
              Cell(QString::number(h.planes_detected) +
                   (h.planes_refitted ? QStringLiteral(" (refitted)") : QString())) +
              Cell(h.groups) + Cell(h.points_used) +
              Cell(static_cast<std::size_t>(h.solver_iterations)) +
              Cell(QString::number(h.cost, 'g', 6)) +
              Cell(QStringLiteral("%1 cm").arg(h.residuals.rms_m * 100, 0, 'f', 2)) +
              Cell(QStringLiteral("%1 cm").arg(h.residuals.median_m * 100, 0, 'f', 2)) +
              Cell(QStringLiteral("%1 deg").arg(h.max_angle_change_deg, 0, 'f', 5)) +
              Cell(QStringLiteral("%1 mm").arg(h.max_lever_change_m * 1000, 0, 'f', 2)) +
              QStringLiteral("</tr>");
    }
    html += QStringLiteral("</table>");
  }
  if (!result.lines.empty()) {
    html += QStringLiteral(
        "<h2>Flight lines</h2><table border='1' cellspacing='0' cellpadding='3'><tr>"
        "<th>line</th><th>duration</th><th>heading</th><th>height</th><th>length</th>"
        "<th>LiDAR points</th></tr>");
    for (const FlightLine& l : result.lines) {
      html += QStringLiteral("<tr>") + Cell(static_cast<std::size_t>(l.id)) +
              Cell(QStringLiteral("%1 s").arg(l.DurationS(), 0, 'f', 1)) +
              Cell(QStringLiteral("%1 deg").arg(l.heading_deg, 0, 'f', 1)) +
              Cell(QStringLiteral("%1 m").arg(l.height_m, 0, 'f', 1)) +
              Cell(QStringLiteral("%1 m").arg(l.length_m, 0, 'f', 0)) + Cell(l.point_count) +
              QStringLiteral("</tr>");
    }
    html += QStringLiteral("</table>");
  }
  const TrajectoryCorrection& correction = result.solve.trajectory;
  if (!correction.empty()) {
    html +=
        QStringLiteral(
            "<h2>INS position correction</h2><p>The slow INS position error the solve "
            "estimated with the extrinsics (linear between knots, with a Gauss-Markov "
            "prior), at each knot; the extrinsics' 1&sigma; includes what it leaves "
            "uncertain.") +
        (correction.knot_attitude_deg.empty()
             ? QString()
             : QStringLiteral(" The INS attitude's slow error was estimated the same way: its mean "
                              "rotation per line is in the table (about the local axes).")) +
        QStringLiteral("</p>") + TrajectoryCorrectionSvg(correction, result.lines) +
        TrajectoryCorrectionTableHtml(correction);
  }
  if (!result.inputs.empty()) {
    html += QStringLiteral(
        "<h2>Input files</h2><table border='1' cellspacing='0' cellpadding='3'><tr>"
        "<th>role</th><th>path</th><th>bytes</th><th>SHA-256</th></tr>");
    for (const InputFile& f : result.inputs) {
      html += QStringLiteral("<tr>") + Cell(QString::fromStdString(f.role).toHtmlEscaped()) +
              Cell(QStringLiteral("<code>%1</code>")
                       .arg(QString::fromStdString(f.path).toHtmlEscaped())) +
              Cell(static_cast<std::size_t>(f.size_bytes)) +
              Cell(QStringLiteral("<code>%1</code>").arg(QString::fromStdString(f.sha256))) +
              QStringLiteral("</tr>");
    }
    html += QStringLiteral("</table>");
  }
  if (!result.timings.empty()) {
    html += QStringLiteral("<h2>Run time</h2><ul>");
    double total = 0.0;
    for (const StageTiming& t : result.timings) {
      html += QStringLiteral("<li>%1: %2 s</li>")
                  .arg(QString::fromStdString(t.stage).toHtmlEscaped())
                  .arg(t.seconds, 0, 'f', 1);
      total += t.seconds;
    }
    html += QStringLiteral("<li>total: %1 s</li></ul>").arg(total, 0, 'f', 1);
  }
  return html;
}

}  // namespace

QString BuildHtmlReport(const CalibrationResult& result, const QString& manifest_path,
                        const std::vector<ReportFigure>& figures) {
  QString html;
  html += QStringLiteral(
      "<!DOCTYPE html><html><head><meta charset='utf-8'><title>boresight calibration "
      "report</title><style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
      "table{border-collapse:collapse}td,th{padding:4px 8px}img{max-width:100%;"
      "border:1px solid #ccc}</style></head><body>");
  html += QStringLiteral("<h1>Calibration report: %1</h1>")
              .arg(QString::fromStdString(result.flight_name).toHtmlEscaped());
  html +=
      QStringLiteral(
          "<p>Flight manifest: <code>%1</code><br>Written %2 by boresight-studio "
          "%3.</p>")
          .arg(manifest_path.toHtmlEscaped(), QDateTime::currentDateTimeUtc().toString(Qt::ISODate),
               QString::fromLatin1(VersionString()));
  html += QStringLiteral("<h2>Result: %1</h2>")
              .arg(result.usable ? QStringLiteral("usable") : QStringLiteral("NOT usable"));
  html += ResultTableHtml(result);
  html += QStringLiteral("<h2>Quality</h2>") + QualityHtml(result);
  html += DetailHtml(result);
  for (const ReportFigure& figure : figures) {
    if (figure.image.isNull()) continue;
    html += QStringLiteral("<h2>%1</h2><img alt='%1' src='%2'>")
                .arg(figure.title.toHtmlEscaped(), PngDataUri(figure.image));
  }
  html += QStringLiteral("</body></html>\n");
  return html;
}

void WriteHtmlReport(const QString& path, const CalibrationResult& result,
                     const QString& manifest_path, const std::vector<ReportFigure>& figures) {
  WriteFileAtomically(path.toStdString(),
                      BuildHtmlReport(result, manifest_path, figures).toStdString());
}

}  // namespace boresight::ui
