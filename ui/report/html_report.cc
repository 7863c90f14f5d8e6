#include "ui/report/html_report.h"

#include <QBuffer>
#include <QDateTime>

#include "core/util/atomic_file.h"
#include "core/util/version.h"
#include "ui/panels/results_panel.h"

namespace boresight::ui {

namespace {

QString PngDataUri(const QImage& image) {
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  image.save(&buffer, "PNG");
  return QStringLiteral("data:image/png;base64,") + QString::fromLatin1(bytes.toBase64());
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
