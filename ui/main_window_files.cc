// MainWindow: opening flights and sessions (dialog, recent flights, drag and drop), the File
// menu's dialogs that write files (session, calibration, points) and the HTML report with its
// pictures.
#include <QComboBox>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QMenu>
#include <QMessageBox>
#include <QMimeData>
#include <QSettings>
#include <QStatusBar>

#include "core/util/error.h"
#include "ui/charts/convergence_chart.h"
#include "ui/charts/difference_map_view.h"
#include "ui/charts/heading_chart.h"
#include "ui/charts/profile_view.h"
#include "ui/main_window.h"
#include "ui/model/flight_session_model.h"
#include "ui/report/html_report.h"
#include "ui/view3d/cloud_view.h"
#include "ui/view3d/vtk_view_widget.h"

namespace boresight::ui {

namespace {
constexpr int kMaxRecent = 8;
const char* kRecentKey = "recentFlights";

bool IsSessionPath(const QString& path) {
  return path.endsWith(QStringLiteral(".json"), Qt::CaseInsensitive);
}
}  // namespace

// --- opening ---------------------------------------------------------------------------------

void MainWindow::OpenInitial(const QString& path, bool demo) {
  if (!path.isEmpty()) {
    OpenPath(path);
    return;
  }
  if (!demo) {
    const QStringList recent = RecentFlights();
    if (!recent.isEmpty() && QFileInfo::exists(recent.front())) {
      model_->OpenFlight(recent.front());
      return;
    }
  }
  model_->OpenDemo();
}

void MainWindow::OpenPath(const QString& path) {
  if (IsSessionPath(path)) {
    model_->OpenSession(path);
  } else {
    model_->OpenFlight(path);
  }
}

void MainWindow::OpenDialog() {
  const QString path = QFileDialog::getOpenFileName(
      this, tr("Open flight manifest"), QString(),
      tr("Flight manifests (*.yaml *.yml);;Sessions (*.json);;All files (*)"));
  if (!path.isEmpty()) OpenPath(path);
}

QStringList MainWindow::RecentFlights() const {
  return QSettings().value(kRecentKey).toStringList();
}

void MainWindow::AddRecentFlight(const QString& path) {
  QStringList recent = RecentFlights();
  recent.removeAll(path);
  recent.prepend(path);
  while (recent.size() > kMaxRecent) recent.removeLast();
  QSettings().setValue(kRecentKey, recent);
  RebuildRecentMenu();
}

void MainWindow::RebuildRecentMenu() {
  recent_menu_->clear();
  const QStringList recent = RecentFlights();
  for (const QString& path : recent) {
    recent_menu_->addAction(path, this, [this, path] { OpenPath(path); });
  }
  recent_menu_->setEnabled(!recent.isEmpty());
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
  if (event->mimeData()->hasUrls()) event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
  const QList<QUrl> urls = event->mimeData()->urls();
  if (!urls.isEmpty() && urls.front().isLocalFile()) OpenPath(urls.front().toLocalFile());
}

// --- saving ----------------------------------------------------------------------------------

void MainWindow::OpenSessionDialog() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Open session"), QString(),
                                                    tr("Sessions (*.json);;All files (*)"));
  if (!path.isEmpty()) model_->OpenSession(path);
}

void MainWindow::SaveSessionDialog() { SaveSessionAs(QString()); }

bool MainWindow::SaveSessionAs(QString path) {
  if (path.isEmpty()) {
    path = QFileDialog::getSaveFileName(this, tr("Save session"), QString(),
                                        tr("Sessions (*.bsession.json *.json)"));
  }
  if (path.isEmpty()) return false;
  if (!path.endsWith(QStringLiteral(".json"), Qt::CaseInsensitive))
    path += QStringLiteral(".bsession.json");
  try {
    model_->SaveSession(path);
    statusBar()->showMessage(tr("Session saved to %1").arg(path), 5000);
    return true;
  } catch (const std::exception& e) {
    ShowMessage(tr("Cannot save session"),
                tr("%1\n\nChoose a folder you can write to.").arg(QString::fromUtf8(e.what())),
                true);
    return false;
  }
}

bool MainWindow::ConfirmClosingWithUnsavedDecisions() {
  QMessageBox::StandardButton answer = unsaved_answer_;
  if (show_message_boxes_) {
    answer = QMessageBox::question(
        this, tr("Unsaved plane decisions"),
        tr("Your manual plane decisions (groups, exclusions, splits) are not saved in a "
           "session. Save them before closing?"),
        QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
  }
  if (answer == QMessageBox::Discard) return true;
  if (answer != QMessageBox::Save) return false;
  // Without message boxes (tests) no file dialog opens: the path set for the answer is taken.
  if (!show_message_boxes_ && unsaved_session_path_.isEmpty()) return false;
  // Closed only once the decisions are saved.
  return SaveSessionAs(show_message_boxes_ ? QString() : unsaved_session_path_) &&
         !model_->has_unsaved_decisions();
}

void MainWindow::ExportPointsDialog() {
  const QString dir =
      QFileDialog::getExistingDirectory(this, tr("Export points: one file per flight line into"));
  if (dir.isEmpty()) return;
  bool ok = false;
  const QString format = QInputDialog::getItem(
      this, tr("Export points"),
      tr("Format (LAS 1.4 point format 6 in the flight's UTM zone; PCD and PLY with double "
         "coordinates):"),
      {QStringLiteral("las"), QStringLiteral("pcd"), QStringLiteral("ply")}, 0, false, &ok);
  if (!ok) return;
  model_->ExportPoints(dir, format);
}

void MainWindow::ExportCalibrationDialog() {
  QString path = QFileDialog::getSaveFileName(this, tr("Export calibration"), QString(),
                                              tr("Calibration (*.yaml)"));
  if (path.isEmpty()) return;
  if (!path.endsWith(QStringLiteral(".yaml"), Qt::CaseInsensitive)) path += QStringLiteral(".yaml");
  try {
    model_->ExportCalibration(path);
    statusBar()->showMessage(tr("Calibration written to %1").arg(path), 5000);
  } catch (const std::exception& e) {
    ShowMessage(tr("Cannot export calibration"), QString::fromUtf8(e.what()), true);
  }
}

void MainWindow::ExportReportDialog() {
  QString path = QFileDialog::getSaveFileName(this, tr("Export report"), QString(),
                                              tr("HTML report (*.html)"));
  if (path.isEmpty()) return;
  if (!path.endsWith(QStringLiteral(".html"), Qt::CaseInsensitive)) path += QStringLiteral(".html");
  try {
    WriteReport(path);
    statusBar()->showMessage(tr("Report written to %1").arg(path), 5000);
  } catch (const std::exception& e) {
    ShowMessage(tr("Cannot write report"), QString::fromUtf8(e.what()), true);
  }
}

void MainWindow::WriteReport(const QString& path) {
  const CalibrationResult* result = model_->result();
  if (result == nullptr) throw Error("there is no calibration to report: run one first");
  if (model_->result_is_summary()) {
    throw Error(
        "this result was restored from a session file of an earlier version, which kept only a "
        "summary; run the calibration again (Calibration > Run calibration), then export");
  }
  std::vector<ReportFigure> figures;
  const int shown = shown_extrinsics_->currentIndex();
  const ColorMode mode = cloud_view_->color_mode();
  cloud_view_->SetColorMode(ColorMode::kGroup);
  ShowCalibratedCloud(false);
  figures.push_back({tr("Cloud with the initial extrinsics (colour by plane group)"),
                     cloud_view_->vtk_widget()->GrabFramebuffer()});
  ShowCalibratedCloud(true);
  figures.push_back(
      {tr("Cloud with the calibrated extrinsics"), cloud_view_->vtk_widget()->GrabFramebuffer()});
  cloud_view_->SetColorMode(mode);
  ShowCalibratedCloud(shown == 1);
  figures.push_back({tr("Heading and height over time"), heading_chart_->grab().toImage()});
  convergence_chart_->FlushNow();
  figures.push_back({tr("Convergence"), convergence_chart_->cost_view()->grab().toImage()});
  figures.push_back(
      {tr("Residuals per round"), convergence_chart_->residual_view()->grab().toImage()});
  // Strip alignment: the difference map before and after, its histogram, the profile.
  for (bool calibrated : {false, true}) {
    const StripDifferenceMap* map = difference_map_view_->map(calibrated);
    if (map == nullptr) continue;
    figures.push_back(
        {tr("Strip-difference map, %1 extrinsics: %2 (%3 m cells)")
             .arg(calibrated ? tr("calibrated") : tr("initial"), DifferenceSummary(map))
             .arg(map->cell_size_m, 0, 'g', 3),
         difference_map_view_->MapImage(calibrated)});
  }
  if (difference_map_view_->map(false) != nullptr) {
    figures.push_back({tr("Histogram of the strip differences, before and after"),
                       difference_map_view_->histogram_view()->grab().toImage()});
  }
  // The profile's points, then its line-pair distances (the tab is put back as it was).
  const bool distances = profile_view_->showing_distances();
  profile_view_->ShowDistances(false);
  if (profile_view_->drawn_points(false) > 0) {
    figures.push_back(
        {tr("Profile: %1").arg(profile_view_->summary_text()), profile_view_->Picture()});
    profile_view_->ShowDistances(true);
    figures.push_back({tr("Line-pair distances along the profile"), profile_view_->Picture()});
  }
  profile_view_->ShowDistances(distances);
  WriteHtmlReport(path, *result, model_->manifest_path(), figures);
}

}  // namespace boresight::ui
