#pragma once
// The HTML calibration report: one self-contained file (pictures embedded as PNG data URIs)
// with the result table, the verdicts and advice, the quality figures, the charts and the
// cloud before and after calibration.

#include <QImage>
#include <QString>
#include <vector>

#include "core/pipeline/pipeline.h"

namespace boresight::ui {

struct ReportFigure {
  QString title;
  QImage image;
};

QString BuildHtmlReport(const CalibrationResult& result, const QString& manifest_path,
                        const std::vector<ReportFigure>& figures);
// Writes the report atomically. Throws Error naming the path.
void WriteHtmlReport(const QString& path, const CalibrationResult& result,
                     const QString& manifest_path, const std::vector<ReportFigure>& figures);

}  // namespace boresight::ui
