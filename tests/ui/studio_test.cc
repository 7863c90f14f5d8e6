// boresight-studio end to end under Xvfb: the demo flight (a small simulated one) is opened
// once for the suite; the tests drive the real widgets and check what the user would see.

#include <gtest/gtest.h>
#include <vtkCoordinate.h>
#include <vtkRenderer.h>

#include <QApplication>
#include <QChartView>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QPixmap>
#include <QPushButton>
#include <QScreen>
#include <QSlider>
#include <QStatusBar>
#include <QTabWidget>
#include <QTest>
#include <cmath>
#include <memory>

#include "core/pipeline/calibration_io.h"
#include "core/util/error.h"
#include "tests/ui/gui_test_support.h"
#include "ui/charts/convergence_chart.h"
#include "ui/charts/heading_chart.h"
#include "ui/main_window.h"
#include "ui/model/flight_session_model.h"
#include "ui/model/session_file.h"
#include "ui/panels/plane_panel.h"
#include "ui/panels/results_panel.h"
#include "ui/panels/slider_spin.h"
#include "ui/panels/tuning_panel.h"
#include "ui/view3d/cloud_view.h"
#include "ui/view3d/vtk_view_widget.h"

namespace boresight::ui {
namespace {

using testing::DistinctColors;
using testing::EnsureApplication;
using testing::GreyStdDev;
using testing::Pump;
using testing::WaitUntil;

// The suite's demo: the built-in "demo" scenario (already small: 58 s of flight).
SimulationOptions SmallDemo() { return ScenarioOptions("demo"); }

// Calibration rounds are capped so that the executable stays under three minutes on two cores.
PipelineOptions TestOptions() {
  PipelineOptions options;
  options.max_outer_iterations = 2;
  options.solver.max_iterations = 25;
  return options;
}

bool Idle(const FlightSessionModel* model) { return !model->busy(); }

// A screenshot of the real window from the X server (the VTK child window is not painted by
// Qt, so QWidget::grab would miss it).
QImage GrabScreen(QWidget* window) {
  QScreen* screen = window->screen();
  return screen->grabWindow(window->winId()).toImage();
}

QString WorkPath(const QString& name) { return QDir::current().filePath(name); }

class StudioTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // The demo flight is cached under the working directory, not the user's cache.
    qputenv("XDG_CACHE_HOME", QDir::current().filePath("cache").toUtf8());
    qputenv("XDG_CONFIG_HOME", QDir::current().filePath("config").toUtf8());
    EnsureApplication();
    window_ = new MainWindow();
    window_->SetShowMessageBoxes(false);
    window_->resize(1270, 980);  // inside the 1280x1024 Xvfb screen
    window_->show();
    FlightSessionModel* model = window_->model();
    model->SetDemoSimulation(SmallDemo(), "test-demo");
    model->SetAutoDetect(false);
    model->SetOptions(TestOptions());
    model->SetAutoDetect(true);
    model->OpenDemo();
    load_ok_ = WaitUntil([&] { return Idle(model); }, 120000) && model->has_flight();
    // The automatic plane detection after loading.
    planes_ok_ =
        load_ok_ && WaitUntil([&] { return Idle(model); }, 60000) && model->planes() != nullptr;
    if (planes_ok_) {
      std::printf("demo: simulate+load %.1f s (%zu points kept, %zu lines), detect %.1f s\n",
                  model->flight()->seconds, model->flight()->raw_points,
                  model->flight()->clouds->size(), model->planes()->seconds);
    }
  }
  static void TearDownTestSuite() {
    delete window_;
    window_ = nullptr;
  }
  void SetUp() override {
    ASSERT_TRUE(load_ok_) << "the demo flight did not load: "
                          << window_->last_message().toStdString();
    ASSERT_TRUE(planes_ok_) << "no plane detection finished: "
                            << window_->last_message().toStdString();
  }
  FlightSessionModel* model() const { return window_->model(); }

  // Runs a calibration to its end; false (with the message shown to the user) when it failed
  // or timed out.
  ::testing::AssertionResult RunCalibrationToEnd() {
    bool finished = false;
    QObject guard;  // disconnects the lambda when this scope ends
    QObject::connect(model(), &FlightSessionModel::calibrationFinished, &guard,
                     [&] { finished = true; });
    model()->RunCalibration();
    if (!WaitUntil([&] { return Idle(model()); }, 120000)) {
      return ::testing::AssertionFailure() << "the calibration did not end within 120 s";
    }
    if (!finished) {
      return ::testing::AssertionFailure()
             << "the calibration failed: " << window_->last_message().toStdString();
    }
    return ::testing::AssertionSuccess();
  }

  static MainWindow* window_;
  static bool load_ok_;
  static bool planes_ok_;
};

MainWindow* StudioTest::window_ = nullptr;
bool StudioTest::load_ok_ = false;
bool StudioTest::planes_ok_ = false;

TEST_F(StudioTest, DemoFlightShowsCloudTrajectoryAndLines) {
  const LoadedFlight* flight = model()->flight();
  ASSERT_NE(flight, nullptr);
  EXPECT_GE(flight->segmentation.lines.size(), 2u);
  EXPECT_GT(window_->cloud_view()->drawn_points(), 1000u);
  EXPECT_LE(window_->cloud_view()->drawn_points(), model()->max_display_points());
  EXPECT_GT(window_->heading_chart()->series_point_count(), 10);
  EXPECT_GT(model()->planes()->planes.size(), 0u);

  // The window fits a 1280-pixel-wide screen.
  EXPECT_LE(window_->width(), 1280);
  VtkViewWidget* vtk = window_->cloud_view()->vtk_widget();
  const QImage image = vtk->GrabFramebuffer();
  ASSERT_FALSE(image.isNull());
  EXPECT_GT(GreyStdDev(image), 5.0);
  EXPECT_GT(DistinctColors(image), 20);  // several flight-line colours, not just background
}

TEST_F(StudioTest, ExtrinsicSliderRedrawsTheCloudQuickly) {
  CloudView* view = window_->cloud_view();
  const std::vector<Eigen::Vector3f> before = view->cloud().points_m;
  const int renders_before = view->vtk_widget()->render_count();
  const QImage image_before = view->vtk_widget()->GrabFramebuffer();
  const Extrinsics extrinsics_before = model()->extrinsics();

  SliderSpin* yaw = window_->tuning_panel()->extrinsic_slider(2);
  QSlider* slider = yaw->slider();
  slider->setValue(slider->value() + slider->maximum() / 10);  // +1 deg of yaw (10 deg span)
  EXPECT_NEAR(model()->extrinsics().yaw_deg, extrinsics_before.yaw_deg + 1.0, 0.02);
  ASSERT_TRUE(WaitUntil([&] { return view->vtk_widget()->render_count() > renders_before; }, 2000));
  const std::vector<Eigen::Vector3f>& after = view->cloud().points_m;
  ASSERT_EQ(after.size(), before.size());
  double max_move = 0.0;
  for (std::size_t i = 0; i < after.size(); ++i) {
    max_move = std::max<double>(max_move, (after[i] - before[i]).norm());
  }
  EXPECT_GT(max_move, 0.1);  // 1 deg at tens of metres range moves points by decimetres
  // Re-georeferencing plus the render stays well within a fraction of a second.
  std::printf("re-georeferenced %zu points in %.2f ms, rendered in %.2f ms\n", after.size(),
              model()->last_georeference_ms(), view->vtk_widget()->last_render_ms());
  EXPECT_LT(model()->last_georeference_ms() + view->vtk_widget()->last_render_ms(), 300.0);
  const QImage image_after = view->vtk_widget()->GrabFramebuffer();
  EXPECT_NE(image_before, image_after);

  // Back to the manifest's value; the cloud returns exactly.
  model()->ResetExtrinsics();
  const std::vector<Eigen::Vector3f>& reset = view->cloud().points_m;
  for (std::size_t i = 0; i < reset.size(); i += 97) {
    EXPECT_LT((reset[i] - before[i]).norm(), 1e-4) << i;
  }
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
}

TEST_F(StudioTest, ClickingALineInTheChartSelectsItInThe3DView) {
  const FlightLine& line = model()->flight()->segmentation.lines.at(1);
  HeadingChart* chart = window_->heading_chart();
  window_->tabs()->setCurrentWidget(chart);
  Pump(100);
  const double start = model()->flight()->trajectory.start_time_gps_sow;
  const double mid_s = 0.5 * (line.begin_time_gps_sow + line.end_time_gps_sow) - start;
  const QPointF at = chart->chart()->mapToPosition(QPointF(mid_s, 0.0));
  QTest::mouseClick(chart->viewport(), Qt::LeftButton, {}, at.toPoint());
  EXPECT_EQ(model()->selected_line(), line.id);
  EXPECT_EQ(chart->selected_line(), line.id);
  // Clicking a point of another line in the 3D view selects that line (or its plane).
  CloudView* view = window_->cloud_view();
  const DisplayCloud& cloud = view->cloud();
  std::size_t target = 0;
  for (std::size_t i = 0; i < cloud.points_m.size(); ++i) {
    if (cloud.line_id[i] == model()->flight()->segmentation.lines.at(0).id &&
        cloud.plane_id[i] < 0) {
      target = i;
      break;
    }
  }
  model()->SelectLine(-1);
  view->vtk_widget()->RenderNow();
  auto coordinate = vtkSmartPointer<vtkCoordinate>::New();
  coordinate->SetCoordinateSystemToWorld();
  const Eigen::Vector3f& p = cloud.points_m[target];
  coordinate->SetValue(p.x(), p.y(), p.z());
  const int* display = coordinate->GetComputedDisplayValue(view->vtk_widget()->renderer());
  const double ratio = view->vtk_widget()->devicePixelRatioF();
  const QPoint click(static_cast<int>(display[0] / ratio),
                     static_cast<int>(view->vtk_widget()->height() - 1 - display[1] / ratio));
  QTest::mouseClick(view->vtk_widget(), Qt::LeftButton, {}, click);
  Pump(50);
  EXPECT_GE(model()->selected_line(), 0)
      << "the click at " << click.x() << "," << click.y() << " picked nothing";
  EXPECT_EQ(chart->selected_line(), model()->selected_line());
  model()->SelectLine(-1);
}

TEST_F(StudioTest, ManualDecisionsChangeTheAssociation) {
  ASSERT_FALSE(model()->association().groups.empty()) << window_->last_message().toStdString();
  const PlaneGroup group = model()->association().groups.front();
  const int plane = model()->PlaneOfRef(group.members.front());
  ASSERT_GE(plane, 0);
  model()->SelectPlane(plane);
  window_->plane_panel()->ExcludeSelectedPlane();
  EXPECT_EQ(model()->GroupOfPlane(plane), -1);
  EXPECT_EQ(model()->manual().excluded.size(), 1u);
  const auto& dropped = model()->association().dropped;
  EXPECT_NE(std::find(dropped.begin(), dropped.end(), group.members.front()), dropped.end());
  model()->ClearManualAssociations();
  EXPECT_TRUE(model()->manual().empty());
  EXPECT_GE(model()->GroupOfPlane(plane), 0);
}

TEST_F(StudioTest, CalibrationRunsToTheEndAndShowsTheCoreResult) {
  ConvergenceChart* chart = window_->convergence_chart();
  int iterations_seen = 0;
  QObject guard;
  QObject::connect(model(), &FlightSessionModel::solverIteration, &guard,
                   [&](int, const SolverIteration&) { ++iterations_seen; });
  ASSERT_TRUE(RunCalibrationToEnd());
  const CalibrationResult* result = model()->result();
  ASSERT_NE(result, nullptr);
  // Whether this flight yields a usable calibration is the core's verdict; the GUI shows it.
  EXPECT_EQ(window_->results_panel()->summary_text().contains("NOT usable"), !result->usable);

  // One chart point per solver iteration, one box per outer round.
  EXPECT_GT(iterations_seen, 0);
  EXPECT_EQ(chart->iteration_count(), iterations_seen);
  EXPECT_EQ(chart->plotted_cost_points(), iterations_seen);
  EXPECT_EQ(chart->plotted_rounds(), static_cast<int>(result->history.size()));
  int solver_iterations = 0;
  for (const OuterIteration& round : result->history) solver_iterations += round.solver_iterations;
  EXPECT_EQ(iterations_seen, solver_iterations);
  // Repaints were throttled, not one per iteration.
  EXPECT_LE(chart->repaint_count(), iterations_seen);

  // The results panel shows exactly what the core returned.
  ResultsPanel* panel = window_->results_panel();
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(panel->CellText(i, ResultsPanel::kEstimate).toStdString(),
              FormatParameter(i, result->estimate[i]).toStdString());
    EXPECT_EQ(panel->CellText(i, ResultsPanel::kInitial).toStdString(),
              FormatParameter(i, result->initial[i]).toStdString());
    EXPECT_FALSE(panel->CellText(i, ResultsPanel::kVerdict).isEmpty());
  }
  std::printf("%s\n", result->BriefReport().c_str());
}

TEST_F(StudioTest, CancelStopsARunWithinASecond) {
  ASSERT_TRUE(Idle(model()));
  const std::shared_ptr<const CalibrationResult> previous = model()->shared_result();
  bool cancelled = false;
  int iterations_after_cancel = 0;
  QObject guard;
  QObject::connect(model(), &FlightSessionModel::jobCancelled, &guard,
                   [&](const QString&) { cancelled = true; });
  model()->RunCalibration();
  ASSERT_EQ(model()->job(), FlightSessionModel::Job::kCalibrating);
  Pump(400);  // let it get going
  ASSERT_TRUE(model()->busy()) << "the run ended before it could be cancelled";
  QElapsedTimer timer;
  timer.start();
  model()->Cancel();
  const qint64 ui_ms = timer.elapsed();
  QObject::connect(model(), &FlightSessionModel::solverIteration, &guard,
                   [&](int, const SolverIteration&) { ++iterations_after_cancel; });
  EXPECT_TRUE(Idle(model()));
  EXPECT_TRUE(cancelled);
  // The worker itself stops at the core's next cancellation check.
  ASSERT_TRUE(WaitUntil([&] { return model()->last_worker_stop_ms() >= 0; }, 10000));
  std::printf("cancel: GUI idle after %lld ms, worker stopped after %.0f ms\n",
              static_cast<long long>(ui_ms), model()->last_worker_stop_ms());
  EXPECT_LT(ui_ms, 100);
  EXPECT_LT(model()->last_worker_stop_ms(), 1000.0);
  // Nothing of the cancelled run reaches the GUI; the previous result stays.
  EXPECT_EQ(iterations_after_cancel, 0);
  EXPECT_EQ(model()->shared_result(), previous);
}

TEST_F(StudioTest, ExportedCalibrationReadsBackWithTheCoreReader) {
  if (model()->result() == nullptr) {
    ASSERT_TRUE(RunCalibrationToEnd());
  }
  const CalibrationResult* result = model()->result();
  const QString path = WorkPath("exported_calibration.yaml");
  QFile::remove(path);
  if (result->usable) {
    model()->ExportCalibration(path);
    const CalibrationFile file = ReadCalibrationYaml(path.toStdString());
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(file.body_from_lidar[i], result->estimate[i], 1e-6) << i;
      EXPECT_NEAR(file.initial_body_from_lidar[i], result->initial[i], 1e-6) << i;
    }
    EXPECT_FALSE(file.inputs.empty());  // provenance of the flight's files
  } else {
    // No file that looks like a calibration is written for an unusable run; the user is told.
    try {
      model()->ExportCalibration(path);
      ADD_FAILURE() << "exporting an unusable calibration did not throw";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("not usable"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(QFile::exists(path));
  }

  const QString report = WorkPath("report.html");
  window_->WriteReport(report);
  QFile html(report);
  ASSERT_TRUE(html.open(QIODevice::ReadOnly));
  const QByteArray text = html.readAll();
  EXPECT_TRUE(text.contains("data:image/png;base64,"));
  EXPECT_GE(text.count("<img"), 4);
}

TEST_F(StudioTest, SessionSavesAndReopens) {
  if (model()->result() == nullptr) {
    ASSERT_TRUE(RunCalibrationToEnd());
  }
  // Distinct values to find again.
  PipelineOptions options = model()->options();
  options.planes.distance_threshold_m = 0.081;
  model()->SetOptions(options);
  Extrinsics extrinsics = model()->extrinsics();
  extrinsics.z_m += 0.03;
  model()->SetExtrinsics(extrinsics);
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  model()->RequestDetection();
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  ASSERT_FALSE(model()->planes()->planes.empty());
  const int plane = 0;
  model()->ExcludePlane(plane);
  const PlaneRef excluded = model()->RefOfPlane(plane);
  const Extrinsics estimate = model()->result()->estimate;

  const QString path = WorkPath("saved.bsession.json");
  model()->SaveSession(path);
  const SessionFile file = ReadSessionFile(path);
  EXPECT_EQ(file.manifest_path, model()->manifest_path());

  // Reopen in a fresh window, as a user would after a restart.
  MainWindow reopened;
  reopened.SetShowMessageBoxes(false);
  reopened.model()->SetDemoSimulation(SmallDemo(), "test-demo");
  reopened.model()->SetOptions(TestOptions());
  reopened.show();
  reopened.OpenPath(path);
  FlightSessionModel* m = reopened.model();
  ASSERT_TRUE(WaitUntil([&] { return m->busy(); }, 2000));
  ASSERT_TRUE(WaitUntil([&] { return Idle(m); }, 60000));  // loading
  ASSERT_TRUE(WaitUntil([&] { return Idle(m); }, 60000));  // plane detection
  ASSERT_TRUE(m->has_flight() && m->planes()) << reopened.last_message().toStdString();
  EXPECT_DOUBLE_EQ(m->options().planes.distance_threshold_m, 0.081);
  EXPECT_NEAR(m->extrinsics().z_m, extrinsics.z_m, 1e-12);
  ASSERT_EQ(m->manual().excluded.size(), 1u);
  EXPECT_EQ(m->manual().excluded.front(), excluded);
  const int reopened_plane = m->PlaneOfRef(excluded);
  EXPECT_GE(reopened_plane, 0);
  EXPECT_EQ(m->GroupOfPlane(reopened_plane), -1);
  ASSERT_NE(m->result(), nullptr);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(m->result()->estimate[i], estimate[i], 1e-9);
  EXPECT_EQ(reopened.results_panel()->CellText(0, ResultsPanel::kEstimate),
            FormatParameter(0, estimate[0]));
  model()->ClearManualAssociations();
}

TEST_F(StudioTest, BadFilesGiveMessagesNotCrashes) {
  const QString missing = WorkPath("no_such_flight.yaml");
  window_->OpenPath(missing);
  EXPECT_TRUE(window_->last_message().contains("no_such_flight.yaml"));
  EXPECT_TRUE(Idle(model()));

  const QString bad = WorkPath("bad_flight.yaml");
  {
    QFile f(bad);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write("this: [is not a flight manifest\n");
  }
  window_->OpenPath(bad);
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 10000));
  EXPECT_TRUE(window_->last_message().contains("bad_flight.yaml"))
      << window_->last_message().toStdString();
  EXPECT_TRUE(model()->has_flight());  // the open flight stays

  const QString bad_session = WorkPath("bad.bsession.json");
  {
    QFile f(bad_session);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write("{\"format\": \"boresight-session\", \"version\": 1, ");
  }
  window_->OpenPath(bad_session);
  EXPECT_TRUE(window_->last_message().contains("bad.bsession.json"))
      << window_->last_message().toStdString();
  EXPECT_TRUE(Idle(model()));
}

// PNGs of the main states for CI artifacts (in the test's working folder), each checked not
// to be blank.
TEST_F(StudioTest, ScreenshotsOfTheMainStatesAreNotBlank) {
  ASSERT_TRUE(RunCalibrationToEnd());  // a full convergence chart
  struct State {
    const char* file;
    std::function<void()> enter;
  };
  model()->SelectPlane(-1);
  model()->SelectLine(-1);
  window_->statusBar()->clearMessage();
  const std::vector<State> states = {
      {"studio_flight_lines.png",
       [&] {
         window_->SetColorMode(int(ColorMode::kFlightLine));
         window_->ShowCalibratedCloud(false);
         window_->tabs()->setCurrentWidget(window_->heading_chart());
       }},
      {"studio_planes.png",
       [&] {
         window_->SetColorMode(int(ColorMode::kPlane));
         window_->tabs()->setCurrentWidget(window_->plane_panel());
       }},
      {"studio_convergence.png",
       [&] {
         window_->SetColorMode(int(ColorMode::kFlightLine));
         window_->ShowCalibratedCloud(true);
         window_->tabs()->setCurrentWidget(window_->convergence_chart());
       }},
      {"studio_results.png",
       [&] {
         window_->SetColorMode(int(ColorMode::kGroup));
         window_->tabs()->setCurrentWidget(window_->results_panel());
       }},
  };
  for (const State& state : states) {
    state.enter();
    window_->cloud_view()->vtk_widget()->RenderNow();
    Pump(300);
    window_->cloud_view()->vtk_widget()->RenderNow();
    const QImage shot = GrabScreen(window_);
    ASSERT_FALSE(shot.isNull()) << state.file;
    EXPECT_TRUE(shot.save(WorkPath(state.file))) << state.file;
    EXPECT_GT(GreyStdDev(shot), 10.0) << state.file;
    // The 3D view's part of the screenshot is drawn too (VTK's native window).
    const QRect vtk_rect(window_->cloud_view()->vtk_widget()->mapTo(window_, QPoint(0, 0)),
                         window_->cloud_view()->vtk_widget()->size());
    EXPECT_GT(GreyStdDev(shot.copy(vtk_rect)), 5.0) << state.file;
    // A README-sized copy: 1000 pixels wide, 256 colours (well under 150 KB).
    const QImage small = shot.scaledToWidth(1000, Qt::SmoothTransformation)
                             .convertToFormat(QImage::Format_Indexed8, Qt::OrderedDither);
    EXPECT_TRUE(small.save(WorkPath(QString("readme_") + state.file)));
  }
  window_->SetColorMode(int(ColorMode::kFlightLine));
  window_->ShowCalibratedCloud(false);
}

}  // namespace
}  // namespace boresight::ui
