#include "ui/main_window.h"

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QChartView>
#include <QCloseEvent>
#include <QComboBox>
#include <QDockWidget>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QScreen>
#include <QScrollArea>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QTabWidget>
#include <QToolBar>
#include <QVBoxLayout>
#include <cmath>

#include "core/util/error.h"
#include "core/util/version.h"
#include "ui/charts/convergence_chart.h"
#include "ui/charts/difference_map_view.h"
#include "ui/charts/heading_chart.h"
#include "ui/charts/profile_view.h"
#include "ui/model/flight_session_model.h"
#include "ui/model/strip_qa_model.h"
#include "ui/panels/plane_panel.h"
#include "ui/panels/results_panel.h"
#include "ui/panels/tuning_panel.h"
#include "ui/report/html_report.h"
#include "ui/view3d/cloud_view.h"
#include "ui/view3d/vtk_view_widget.h"

namespace boresight::ui {

namespace {
// QSettings keys of the window's layout.
const char* kWindowGroup = "window";
const char* kGeometryKey = "geometry";
const char* kStateKey = "state";
const char* kSplitterKey = "splitter";
const char* kTabKey = "tab";
}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle(QStringLiteral("boresight-studio %1").arg(VersionString()));
  setAcceptDrops(true);
  model_ = new FlightSessionModel(this);

  // Centre: the 3D view with its display controls, the tabs beside it.
  auto* splitter = new QSplitter(Qt::Horizontal, this);
  splitter->setObjectName("viewTabsSplitter");
  splitter_ = splitter;
  auto* view_box = new QWidget(splitter);
  auto* view_layout = new QVBoxLayout(view_box);
  view_layout->setContentsMargins(0, 0, 0, 0);
  auto* view_bar = new QHBoxLayout();
  view_bar->addWidget(new QLabel(tr("Colour by"), view_box));
  color_mode_ = new QComboBox(view_box);
  for (ColorMode m : {ColorMode::kFlightLine, ColorMode::kPlane, ColorMode::kGroup,
                      ColorMode::kHeight, ColorMode::kIntensity}) {
    color_mode_->addItem(tr(ToString(m)), int(m));
  }
  view_bar->addWidget(color_mode_);
  view_bar->addSpacing(12);
  view_bar->addWidget(new QLabel(tr("Cloud with"), view_box));
  shown_extrinsics_ = new QComboBox(view_box);
  shown_extrinsics_->addItem(tr("initial extrinsics"));
  shown_extrinsics_->addItem(tr("calibrated extrinsics"));
  shown_extrinsics_->setToolTip(
      tr("Georeference the cloud with the initial (tuned) extrinsics "
         "or with the last calibration: before / after."));
  shown_extrinsics_->setEnabled(false);
  view_bar->addWidget(shown_extrinsics_);
  for (QComboBox* combo : {color_mode_, shown_extrinsics_}) {
    combo->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
    combo->setMinimumContentsLength(8);
  }
  view_bar->addStretch(1);
  view_layout->addLayout(view_bar);
  cloud_view_ = new CloudView(view_box);
  view_layout->addWidget(cloud_view_, 1);

  tabs_ = new QTabWidget(splitter);
  heading_chart_ = new HeadingChart(tabs_);
  convergence_chart_ = new ConvergenceChart(tabs_);
  plane_panel_ = new PlanePanel(model_, tabs_);
  results_panel_ = new ResultsPanel(tabs_);
  tabs_->addTab(heading_chart_, tr("Flight lines"));
  tabs_->addTab(plane_panel_, tr("Planes"));
  tabs_->addTab(convergence_chart_, tr("Convergence"));
  tabs_->addTab(results_panel_, tr("Results"));
  profile_view_ = new ProfileView(tabs_);
  difference_map_view_ = new DifferenceMapView(tabs_);
  tabs_->addTab(profile_view_, tr("Profile"));
  tabs_->addTab(difference_map_view_, tr("Difference map"));
  splitter->addWidget(view_box);
  splitter->addWidget(tabs_);
  // The tabs get about half: their tables and chart legends need the width.
  splitter->setStretchFactor(0, 1);
  splitter->setStretchFactor(1, 1);
  splitter->setSizes({520, 520});
  setCentralWidget(splitter);

  // Left: the tuning panel.
  tuning_panel_ = new TuningPanel();
  auto* scroll = new QScrollArea();
  scroll->setWidget(tuning_panel_);
  scroll->setWidgetResizable(true);
  scroll->setMinimumWidth(320);
  auto* dock = new QDockWidget(tr("Tuning"), this);
  dock->setObjectName("tuningDock");
  dock->setWidget(scroll);
  dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
  addDockWidget(Qt::LeftDockWidgetArea, dock);

  // Bottom: progress of the running job.
  status_label_ = new QLabel(tr("Ready."), this);
  progress_bar_ = new QProgressBar(this);
  progress_bar_->setMaximumWidth(260);
  progress_bar_->setRange(0, 1000);
  progress_bar_->setVisible(false);
  cancel_button_ = new QPushButton(tr("Cancel"), this);
  cancel_button_->setVisible(false);
  statusBar()->addWidget(status_label_, 1);
  statusBar()->addPermanentWidget(progress_bar_);
  statusBar()->addPermanentWidget(cancel_button_);

  BuildMenus();
  ConnectModel();
  ConnectStripQa();
  // Without a flight the panel shows the model's values (the defaults), not its sliders' ends.
  tuning_panel_->SetValues(model_->options(), model_->extrinsics(), model_->reference_extrinsics());
  OnJobChanged();
  RestoreWindowState();
}

MainWindow::~MainWindow() = default;

QString MainWindow::status_text() const { return status_label_->text(); }

void MainWindow::SaveWindowState() const {
  QSettings settings;
  settings.beginGroup(kWindowGroup);
  settings.setValue(kGeometryKey, saveGeometry());
  settings.setValue(kStateKey, saveState());
  settings.setValue(kSplitterKey, splitter_->saveState());
  settings.setValue(kTabKey, tabs_->currentIndex());
}

void MainWindow::RestoreWindowState() {
  QSettings settings;
  settings.beginGroup(kWindowGroup);
  if (!settings.contains(kGeometryKey) ||
      !restoreGeometry(settings.value(kGeometryKey).toByteArray())) {
    // The first time: 1440x880, or less on a smaller screen.
    QSize size(1440, 880);
    if (screen() != nullptr) size = size.boundedTo(screen()->availableSize() * 0.95);
    resize(size);
  }
  restoreState(settings.value(kStateKey).toByteArray());
  splitter_->restoreState(settings.value(kSplitterKey).toByteArray());
  const int tab = settings.value(kTabKey, 0).toInt();
  if (tab >= 0 && tab < tabs_->count()) tabs_->setCurrentIndex(tab);
}

void MainWindow::BuildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* open = file->addAction(tr("&Open flight…"), this, &MainWindow::OpenDialog);
  open->setShortcut(QKeySequence::Open);
  QAction* demo = file->addAction(tr("Open &demo flight"), model_, &FlightSessionModel::OpenDemo);
  recent_menu_ = file->addMenu(tr("Open &recent"));
  RebuildRecentMenu();
  file->addSeparator();
  file->addAction(tr("Open &session…"), this, &MainWindow::OpenSessionDialog);
  save_session_action_ =
      file->addAction(tr("&Save session…"), this, &MainWindow::SaveSessionDialog);
  save_session_action_->setShortcut(QKeySequence::Save);
  file->addSeparator();
  export_action_ = file->addAction(tr("&Export calibration (YAML)…"), this,
                                   &MainWindow::ExportCalibrationDialog);
  report_action_ =
      file->addAction(tr("Export &report (HTML)…"), this, &MainWindow::ExportReportDialog);
  export_points_action_ =
      file->addAction(tr("Export &points (LAS, PCD, PLY)…"), this, &MainWindow::ExportPointsDialog);
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  // How many of the line clouds' points the 3D view draws (evenly thinned).
  QMenu* view = menuBar()->addMenu(tr("&View"));
  auto* budget = new QActionGroup(this);
  for (int points : {300000, 1000000, 2000000}) {
    QAction* action =
        view->addAction(points < 1000000 ? tr("Draw %1 k points").arg(points / 1000)
                                         : tr("Draw %1 M points").arg(points / 1000000));
    action->setObjectName(QString("drawPoints%1").arg(points));
    action->setCheckable(true);
    action->setChecked(static_cast<std::size_t>(points) == model_->max_display_points());
    action->setStatusTip(
        tr("While an extrinsic slider moves, a cloud too large to redraw at once is previewed "
           "thinned, and drawn whole once the slider rests."));
    budget->addAction(action);
    connect(action, &QAction::triggered, this,
            [this, points] { model_->SetMaxDisplayPoints(static_cast<std::size_t>(points)); });
  }

  QMenu* calibration = menuBar()->addMenu(tr("&Calibration"));
  detect_action_ =
      calibration->addAction(tr("&Detect planes"), model_, &FlightSessionModel::RequestDetection);
  run_action_ =
      calibration->addAction(tr("&Run calibration"), model_, &FlightSessionModel::RunCalibration);
  run_action_->setShortcut(Qt::CTRL | Qt::Key_R);
  cancel_action_ = calibration->addAction(tr("&Cancel"), model_, &FlightSessionModel::Cancel);
  cancel_action_->setShortcut(Qt::Key_Escape);
  calibration->addSeparator();
  calibration->addAction(tr("Clear manual plane decisions"), model_,
                         &FlightSessionModel::ClearManualAssociations);

  QToolBar* toolbar = addToolBar(tr("Main"));
  toolbar->setObjectName("mainToolbar");
  toolbar->addAction(open);
  toolbar->addAction(demo);
  toolbar->addSeparator();
  toolbar->addAction(detect_action_);
  toolbar->addAction(run_action_);
  toolbar->addAction(cancel_action_);
  toolbar->addSeparator();
  toolbar->addAction(export_action_);
  toolbar->addAction(report_action_);
}

void MainWindow::ConnectModel() {
  connect(model_, &FlightSessionModel::jobChanged, this, &MainWindow::OnJobChanged);
  connect(model_, &FlightSessionModel::progress, this, [this](const QString& stage, double f) {
    status_label_->setText(stage);
    if (f < 0) {
      progress_bar_->setRange(0, 0);
    } else {
      progress_bar_->setRange(0, 1000);
      progress_bar_->setValue(static_cast<int>(f * 1000));
    }
  });
  connect(cancel_button_, &QPushButton::clicked, model_, &FlightSessionModel::Cancel);
  connect(model_, &FlightSessionModel::flightLoaded, this, &MainWindow::OnFlightLoaded);
  connect(model_, &FlightSessionModel::displayChanged, this, [this](bool reset_camera) {
    cloud_view_->SetCloud(model_->display_cloud(), reset_camera);
    if (shown_extrinsics_->currentIndex() == 1) ShowCalibratedCloud(true);
  });
  connect(model_, &FlightSessionModel::displayMoved, this, [this] {
    if (shown_extrinsics_->currentIndex() == 1) {
      const QSignalBlocker block(shown_extrinsics_);
      shown_extrinsics_->setCurrentIndex(0);
    }
    cloud_view_->UpdatePositions(model_->display_cloud().points_m);
    awaited_draw_ = AwaitedDraw::kMove;
  });
  connect(model_, &FlightSessionModel::displayPreviewMoved, this, [this] {
    cloud_view_->ShowPreview(model_->preview_positions(), model_->preview_display_index());
    awaited_draw_ = AwaitedDraw::kPreview;
  });
  // Each draw of the whole cloud sets the slider preview's stride; the draw after a move
  // shows the move's cost in the panel.
  connect(cloud_view_->vtk_widget(), &VtkViewWidget::rendered, this, [this] {
    const double draw_ms = cloud_view_->vtk_widget()->last_render_ms();
    if (!cloud_view_->showing_preview()) model_->SetLastDrawMs(draw_ms);
    if (awaited_draw_ == AwaitedDraw::kMove && !cloud_view_->showing_preview()) {
      tuning_panel_->SetRedrawTime(model_->last_georeference_ms(), draw_ms,
                                   cloud_view_->drawn_points(), cloud_view_->drawn_points(), false);
    } else if (awaited_draw_ == AwaitedDraw::kPreview && cloud_view_->showing_preview()) {
      tuning_panel_->SetRedrawTime(model_->last_preview_georeference_ms(), draw_ms,
                                   cloud_view_->preview_points(), cloud_view_->drawn_points(),
                                   true);
    }
    awaited_draw_ = AwaitedDraw::kNone;
  });
  connect(model_, &FlightSessionModel::selectionChanged, this, [this] {
    cloud_view_->SetSelectedPlane(model_->selected_plane());
    cloud_view_->SetSelectedLine(model_->selected_plane() >= 0 ? -1 : model_->selected_line());
    heading_chart_->SetSelectedLine(model_->selected_line());
  });
  connect(model_, &FlightSessionModel::optionsChanged, this, [this] {
    tuning_panel_->SetValues(model_->options(), model_->extrinsics(),
                             model_->reference_extrinsics());
  });
  connect(model_, &FlightSessionModel::extrinsicsChanged, this, [this] {
    // Edits that came from the panel itself are already shown (and may be mid-drag).
    const Extrinsics shown = tuning_panel_->extrinsics();
    bool same = true;
    for (int i = 0; i < 6; ++i) same = same && std::abs(shown[i] - model_->extrinsics()[i]) < 1e-9;
    if (same) return;
    tuning_panel_->SetValues(model_->options(), model_->extrinsics(),
                             model_->reference_extrinsics());
  });
  connect(model_, &FlightSessionModel::calibrationStarted, this, [this] {
    calibration_running_ = true;
    convergence_chart_->Clear();
    tabs_->setCurrentWidget(convergence_chart_);
  });
  connect(model_, &FlightSessionModel::solverIteration, convergence_chart_,
          &ConvergenceChart::AddSolverIteration);
  connect(model_, &FlightSessionModel::outerIteration, convergence_chart_,
          &ConvergenceChart::AddOuterIteration);
  connect(model_, &FlightSessionModel::calibrationFinished, this,
          &MainWindow::OnCalibrationFinished);
  connect(model_, &FlightSessionModel::errorOccurred, this,
          [this](const QString& title, const QString& text) {
            // Without a flight, the status bar keeps what happened (not the failed job's last
            // stage), and the panel the values in effect (the defaults).
            if (!model_->busy() && !model_->has_flight()) {
              status_label_->setText(tr("%1: %2").arg(title, text.section('\n', 0, 0)));
              tuning_panel_->SetValues(model_->options(), model_->extrinsics(),
                                       model_->reference_extrinsics());
            }
            ShowMessage(title, text, true);
          });
  connect(model_, &FlightSessionModel::statusMessage, this, [this](const QString& text) {
    status_label_->setText(text);
    statusBar()->showMessage(text, 6000);  // over the running job's stages for a while
  });
  connect(model_, &FlightSessionModel::notice, this,
          [this](const QString& text) { ShowMessage(tr("Note"), text, false); });
  connect(model_, &FlightSessionModel::pointsExported, this, [this](const QString& report) {
    statusBar()->showMessage(report.section('\n', 0, 0), 8000);
    ShowMessage(tr("Points exported"), report, false);
  });
  connect(model_, &FlightSessionModel::jobCancelled, this,
          [this](const QString& what) { status_label_->setText(tr("%1 cancelled.").arg(what)); });

  // Widgets -> model.
  connect(tuning_panel_, &TuningPanel::extrinsicsEdited, model_,
          &FlightSessionModel::EditExtrinsics);
  connect(tuning_panel_, &TuningPanel::optionsEdited, this, [this] {
    PipelineOptions options = model_->options();
    tuning_panel_->ApplyTo(&options);
    model_->SetOptions(options);
  });
  connect(tuning_panel_, &TuningPanel::autoDetectToggled, model_,
          &FlightSessionModel::SetAutoDetect);
  connect(tuning_panel_, &TuningPanel::detectRequested, model_,
          &FlightSessionModel::RequestDetection);
  connect(tuning_panel_, &TuningPanel::resetExtrinsicsRequested, model_,
          &FlightSessionModel::ResetExtrinsics);
  connect(color_mode_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this] {
    cloud_view_->SetColorMode(static_cast<ColorMode>(color_mode_->currentData().toInt()));
  });
  connect(shown_extrinsics_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int index) { ShowCalibratedCloud(index == 1); });
  connect(cloud_view_, &CloudView::pointPicked, this,
          [this](int index, Qt::KeyboardModifiers modifiers) {
            if (profile_view_->picking()) {  // the profile's ends, in the local frame
              const Eigen::Vector3d p =
                  cloud_view_->cloud().points_m[index].cast<double>() + model_->display_origin();
              profile_view_->AddPickedPoint(p.head<2>());
              return;
            }
            const int plane = model_->PlaneOfDisplayPoint(index);
            if (plane >= 0) {
              model_->SelectPlane(plane, modifiers & Qt::ControlModifier);
            } else {
              model_->SelectPlane(-1);
              model_->SelectLine(model_->LineOfDisplayPoint(index));
            }
          });
  connect(heading_chart_, &HeadingChart::lineClicked, this, [this](int line_id) {
    model_->SelectPlane(-1);
    model_->SelectLine(model_->selected_line() == line_id ? -1 : line_id);
  });
}

void MainWindow::ConnectStripQa() {
  StripQaModel* qa = model_->strip_qa();
  connect(qa, &StripQaModel::sectionChanged, this, [this, qa] {
    const ProfileSection& s = qa->section();
    profile_view_->SetSection(s);
    // Its outline in the 3D view.
    const Eigen::Vector2d origin = model_->display_origin().head<2>();
    const Eigen::Vector2d u = (s.b_m - s.a_m).normalized(), n(-u.y(), u.x());
    const Eigen::Vector2d half = 0.5 * s.width_m * n;
    std::vector<Eigen::Vector2f> corners;
    if (s.Valid()) {
      const Eigen::Vector2d ends[] = {s.a_m - half, s.b_m - half, s.b_m + half, s.a_m + half};
      for (const Eigen::Vector2d& c : ends) corners.push_back((c - origin).cast<float>());
    }
    cloud_view_->SetSectionOutline(corners);
  });
  connect(qa, &StripQaModel::profilesChanged, this, [this, qa] {
    profile_view_->SetProfiles(qa->profile_initial(), qa->profile_calibrated());
  });
  connect(qa, &StripQaModel::mapsChanged, this, [this, qa] {
    const bool had_calibrated = difference_map_view_->map(true) != nullptr;
    difference_map_view_->SetMaps(qa->map_initial(), qa->map_calibrated());
    // The first calibrated map is shown; after that the toggle stays where the user put it.
    if (!had_calibrated && qa->map_calibrated()) difference_map_view_->ShowCalibrated(true);
  });
  connect(qa, &StripQaModel::failed, this, [this](const QString& message) {
    statusBar()->showMessage(tr("Strip QA: %1").arg(message), 8000);
  });
  connect(profile_view_, &ProfileView::sectionEdited, qa,
          [qa](const ProfileSection& section) { qa->SetSection(section); });
  connect(difference_map_view_, &DifferenceMapView::cellSizeEdited, qa, [qa](double cell_m) {
    StripDifferenceOptions options = qa->map_options();
    options.cell_size_m = cell_m;
    qa->SetMapOptions(options);
  });
}

void MainWindow::OnJobChanged() {
  const bool busy = model_->busy();
  const bool has_flight = model_->has_flight();
  const bool calibrating = model_->job() == FlightSessionModel::Job::kCalibrating;
  run_action_->setEnabled(has_flight && !calibrating &&
                          model_->job() != FlightSessionModel::Job::kLoading);
  detect_action_->setEnabled(has_flight && !busy);
  cancel_action_->setEnabled(busy);
  cancel_button_->setVisible(busy);
  progress_bar_->setVisible(busy);
  const bool full_result = model_->result() != nullptr && !model_->result_is_summary();
  export_action_->setEnabled(full_result && model_->result()->usable);
  report_action_->setEnabled(full_result);
  export_points_action_->setEnabled(has_flight && !busy);
  save_session_action_->setEnabled(has_flight);
  tuning_panel_->SetState(has_flight, busy);
  if (!busy && calibration_running_) {
    // Finished, cancelled or failed: the chart shows the run of the result in effect.
    calibration_running_ = false;
    ShowRestoredConvergence();
  }
  switch (model_->job()) {
    case FlightSessionModel::Job::kNone:
      if (has_flight) {
        status_label_->setText(tr("%1 — %2 lines, %3 planes.")
                                   .arg(QString::fromStdString(model_->flight()->name))
                                   .arg(model_->flight()->segmentation.lines.size())
                                   .arg(model_->planes() ? model_->planes()->planes.size() : 0));
      } else {
        status_label_->setText(tr("No flight open: File > Open flight…, or Open demo flight."));
      }
      break;
    case FlightSessionModel::Job::kLoading:
      status_label_->setText(tr("Loading…"));
      break;
    case FlightSessionModel::Job::kDetecting:
      status_label_->setText(tr("Detecting planes…"));
      break;
    case FlightSessionModel::Job::kCalibrating:
      status_label_->setText(tr("Calibrating…"));
      break;
    case FlightSessionModel::Job::kExporting:
      status_label_->setText(tr("Exporting points…"));
      break;
  }
}

void MainWindow::OnFlightLoaded() {
  const LoadedFlight* flight = model_->flight();
  setWindowTitle(QStringLiteral("%1 — boresight-studio %2")
                     .arg(QString::fromStdString(flight->name), VersionString()));
  cloud_view_->SetTrajectory(model_->display_trajectory());
  heading_chart_->SetData(model_->heading_chart_data());
  if (model_->result()) {
    results_panel_->SetResult(*model_->result());
  } else {
    results_panel_->Clear();
  }
  ShowRestoredConvergence();
  shown_extrinsics_->setCurrentIndex(0);
  shown_extrinsics_->setEnabled(model_->result() != nullptr);
  if (model_->manifest_path() != model_->DemoManifestPath())
    AddRecentFlight(model_->manifest_path());
  OnJobChanged();
}

void MainWindow::ShowRestoredConvergence() {
  convergence_chart_->Clear();
  const CalibrationResult* result = model_->result();
  if (result == nullptr) return;
  if (model_->solver_trace() != nullptr) {
    for (const SolverTraceEntry& e : *model_->solver_trace()) {
      convergence_chart_->AddSolverIteration(e.outer_iteration, e.iteration);
    }
  }
  for (const OuterIteration& round : result->history) convergence_chart_->AddOuterIteration(round);
  convergence_chart_->FlushNow();
}

void MainWindow::OnCalibrationFinished() {
  convergence_chart_->FlushNow();
  if (model_->result()) {
    results_panel_->SetResult(*model_->result());
    shown_extrinsics_->setEnabled(true);
    if (model_->job() == FlightSessionModel::Job::kNone) tabs_->setCurrentWidget(results_panel_);
  }
  OnJobChanged();
}

void MainWindow::SetColorMode(int mode) {
  color_mode_->setCurrentIndex(color_mode_->findData(mode));
  cloud_view_->SetColorMode(static_cast<ColorMode>(mode));
}

void MainWindow::ShowCalibratedCloud(bool calibrated) {
  const CalibrationResult* result = model_->result();
  {
    const QSignalBlocker block(shown_extrinsics_);
    shown_extrinsics_->setCurrentIndex(calibrated && result != nullptr ? 1 : 0);
  }
  if (calibrated && result != nullptr) {
    cloud_view_->UpdatePositions(model_->DisplayPositions(result->estimate));
  } else {
    cloud_view_->UpdatePositions(model_->display_cloud().points_m);
  }
}

void MainWindow::ShowMessage(const QString& title, const QString& text, bool error) {
  last_message_ = title + ": " + text;
  statusBar()->showMessage(title, 8000);
  if (!show_message_boxes_) return;
  auto* box = new QMessageBox(error ? QMessageBox::Warning : QMessageBox::Information, title, text,
                              QMessageBox::Ok, this);
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->setModal(false);
  box->show();
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (model_->has_unsaved_decisions() && !ConfirmClosingWithUnsavedDecisions()) {
    event->ignore();
    return;
  }
  SaveWindowState();
  model_->Cancel();
  QMainWindow::closeEvent(event);
}

}  // namespace boresight::ui
