#pragma once
// The main window: lays out one widget per concern around the session model and wires their
// signals. It owns no flight state (FlightSessionModel does) and runs no algorithm.
//
//   centre : 3D view of the cloud (view3d/) | tabs: flight lines chart, convergence, planes,
//            results, profile, strip-difference map (charts/, panels/)
//   left   : tuning panel (options and initial extrinsics)
//   bottom : status bar with the running job's progress and a Cancel button
//
// The window's geometry, its docks, the view/tabs splitter and the current tab are kept in
// QSettings (group "window") when it closes and restored when the next one opens.

#include <QMainWindow>
#include <QMessageBox>
#include <QStringList>

class QAction;
class QComboBox;
class QLabel;
class QMenu;
class QProgressBar;
class QPushButton;
class QSplitter;
class QTabWidget;

namespace boresight::ui {

class CloudView;
class ConvergenceChart;
class DifferenceMapView;
class ProfileView;
class FlightSessionModel;
class HeadingChart;
class PlanePanel;
class ResultsPanel;
class TuningPanel;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  // What to open at start: `path` (manifest or session) if given, else the demo if `demo`,
  // else the most recent flight if it still exists, else the demo.
  void OpenInitial(const QString& path, bool demo);
  void OpenPath(const QString& path);  // a manifest (.yaml) or a session (.json)

  // Colours the 3D view (and shows the choice in the view's combo box).
  void SetColorMode(int mode);
  // Show the cloud georeferenced with the calibrated extrinsics (true) or the initial ones.
  void ShowCalibratedCloud(bool calibrated);
  // Writes the HTML report (charts and before/after pictures embedded). Throws Error.
  void WriteReport(const QString& path);

  FlightSessionModel* model() const { return model_; }
  CloudView* cloud_view() const { return cloud_view_; }
  HeadingChart* heading_chart() const { return heading_chart_; }
  ConvergenceChart* convergence_chart() const { return convergence_chart_; }
  TuningPanel* tuning_panel() const { return tuning_panel_; }
  PlanePanel* plane_panel() const { return plane_panel_; }
  ResultsPanel* results_panel() const { return results_panel_; }
  ProfileView* profile_view() const { return profile_view_; }
  DifferenceMapView* difference_map_view() const { return difference_map_view_; }
  QTabWidget* tabs() const { return tabs_; }
  QSplitter* splitter() const { return splitter_; }
  // What the status bar says, apart from passing notes (tests).
  QString status_text() const;
  // The last error or notice shown to the user (tests).
  QString last_message() const { return last_message_; }
  QStringList RecentFlights() const;
  // Messages are shown in non-modal boxes; tests switch them off.
  void SetShowMessageBoxes(bool show) { show_message_boxes_ = show; }
  // Closing the window with manual plane decisions not saved in a session asks: Save (a
  // session file chosen then), Discard or Cancel. Without message boxes (tests) `answer` is
  // taken instead (default Discard), and Save writes to `session_path`.
  void SetUnsavedDecisionsAnswer(QMessageBox::StandardButton answer,
                                 const QString& session_path = QString()) {
    unsaved_answer_ = answer;
    unsaved_session_path_ = session_path;
  }

 protected:
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;
  void closeEvent(QCloseEvent* event) override;

 private:
  void BuildMenus();
  void SaveWindowState() const;
  void RestoreWindowState();
  void ConnectModel();
  void ConnectStripQa();  // the profile and difference-map tabs
  void OnJobChanged();
  void OnFlightLoaded();
  void OnCalibrationFinished();
  // The convergence chart of the current result (its solver trace and rounds), e.g. after
  // reopening a session or when a run was cancelled or failed.
  void ShowRestoredConvergence();
  void ShowMessage(const QString& title, const QString& text, bool error);
  void AddRecentFlight(const QString& path);
  void RebuildRecentMenu();
  void OpenDialog();
  void OpenSessionDialog();
  void SaveSessionDialog();
  // Saves the session to `path` (empty: asks for one); says so or shows the error.
  bool SaveSessionAs(QString path);
  // Asks about unsaved manual decisions before closing; true when the window may close.
  bool ConfirmClosingWithUnsavedDecisions();
  void ExportCalibrationDialog();
  void ExportPointsDialog();
  void ExportReportDialog();

  FlightSessionModel* model_ = nullptr;
  CloudView* cloud_view_ = nullptr;
  HeadingChart* heading_chart_ = nullptr;
  ConvergenceChart* convergence_chart_ = nullptr;
  TuningPanel* tuning_panel_ = nullptr;
  PlanePanel* plane_panel_ = nullptr;
  ResultsPanel* results_panel_ = nullptr;
  ProfileView* profile_view_ = nullptr;
  DifferenceMapView* difference_map_view_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  QSplitter* splitter_ = nullptr;
  QComboBox* color_mode_ = nullptr;
  QComboBox* shown_extrinsics_ = nullptr;
  // The draw the view's next `rendered` reports: after a slider move or its preview.
  enum class AwaitedDraw { kNone, kMove, kPreview };
  AwaitedDraw awaited_draw_ = AwaitedDraw::kNone;
  QMenu* recent_menu_ = nullptr;
  QAction* run_action_ = nullptr;
  QAction* cancel_action_ = nullptr;
  QAction* detect_action_ = nullptr;
  QAction* export_action_ = nullptr;
  QAction* export_points_action_ = nullptr;
  QAction* report_action_ = nullptr;
  QAction* save_session_action_ = nullptr;
  QProgressBar* progress_bar_ = nullptr;
  QLabel* status_label_ = nullptr;
  QPushButton* cancel_button_ = nullptr;
  QString last_message_;
  bool show_message_boxes_ = true;
  QMessageBox::StandardButton unsaved_answer_ = QMessageBox::Discard;
  QString unsaved_session_path_;
  bool calibration_running_ = false;
};

}  // namespace boresight::ui
