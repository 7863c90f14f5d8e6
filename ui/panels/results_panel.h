#pragma once
// The outcome of a calibration: the six values with their 1 sigma, a determined / not
// determined verdict per parameter with the core's advice, and the quality figures.

#include <QWidget>

#include "core/pipeline/pipeline.h"

class QLabel;
class QTableWidget;
class QTextBrowser;

namespace boresight::ui {

class ResultsPanel : public QWidget {
  Q_OBJECT

 public:
  explicit ResultsPanel(QWidget* parent = nullptr);

  void SetResult(const CalibrationResult& result);
  void Clear();

  // Text of a table cell (tests): row = parameter roll..z, column = kColumn*.
  QString CellText(int row, int column) const;
  QString summary_text() const;
  QString details_text() const;  // the quality figures and advice, as plain text

  enum Column { kName, kInitial, kEstimate, kSigma, kFloor, kChange, kVerdict, kColumnCount };

 private:
  QLabel* headline_ = nullptr;
  QTableWidget* table_ = nullptr;
  QTextBrowser* details_ = nullptr;
};

// HTML fragments shared with the report.
QString ResultTableHtml(const CalibrationResult& result);
QString QualityHtml(const CalibrationResult& result);
// "0.123 deg" / "0.0456 m" with the right number of decimals for parameter i.
QString FormatParameter(int i, double value);
// The number alone, as the results table shows it (the unit is in the row's name).
QString FormatValue(int i, double value);

}  // namespace boresight::ui
