// boresight-studio end to end under Xvfb: the demo flight (a small simulated one) is opened
// once for the suite; the tests drive the real widgets and check what the user would see.

#include <gtest/gtest.h>
#include <vtkCoordinate.h>
#include <vtkRenderer.h>

#include <QAction>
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
#include <numeric>
#include <set>

#include "core/flight/las_reader.h"
#include "core/pipeline/calibration_io.h"
#include "core/pipeline/manual_decisions.h"
#include "core/pipeline/pipeline.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "tests/ui/gui_test_support.h"
#include "ui/charts/convergence_chart.h"
#include "ui/charts/difference_map_view.h"
#include "ui/charts/heading_chart.h"
#include "ui/charts/profile_view.h"
#include "ui/main_window.h"
#include "ui/model/flight_session_model.h"
#include "ui/model/session_file.h"
#include "ui/model/strip_qa_model.h"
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

// Of `candidates` (indices into the model's beam-group planes, in order of preference), the
// first that a plane detected per whole line covers (MatchPlane), as the model detects them
// once a decision is taken; -1 when none is. A decision on a plane without one is not applied
// (the app says so); those tests are about the ones that are.
int FirstCoveredBeamPlane(const FlightSessionModel* model, const std::vector<int>& candidates) {
  PipelineOptions whole_lines = model->options();
  whole_lines.beam_groups = 1;
  const std::vector<LineCloud>& clouds = *model->flight()->clouds;
  const RoundPlanes whole = DetectRoundPlanes(clouds, model->extrinsics(), whole_lines, 0);
  for (int index : candidates) {
    PlaneFootprint footprint;
    footprint.plane = model->planes()->planes[index];
    footprint.flight_line = model->planes()->FlightLineOf(footprint.plane.line_id);
    if (MatchPlane(footprint, clouds[footprint.flight_line], model->extrinsics(), whole.planes) >=
        0) {
      return index;
    }
  }
  return -1;
}

// The calibration YAML keeps 12 significant digits.
double YamlTolerance(double value) { return 1e-11 * std::max(1.0, std::abs(value)); }

// A screenshot of the real window from the X server (the VTK child window is not painted by
// Qt, so QWidget::grab would miss it).
QImage GrabScreen(QWidget* window) {
  QScreen* screen = window->screen();
  return screen->grabWindow(window->winId()).toImage();
}

QString WorkPath(const QString& name) { return QDir::current().filePath(name); }

// A second window as the tests' first one is set up (the same demo and options), shown.
void PrepareSecondWindow(MainWindow* window) {
  window->SetShowMessageBoxes(false);
  window->model()->SetDemoSimulation(SmallDemo(), "test-demo");
  window->model()->SetOptions(TestOptions());
  window->show();
}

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
    // BORESIGHT_STUDIO_TEST_FLIGHT: another flight's manifest instead of the demo (e.g. the
    // README's captures of `recommended`, or the app against the CLI on a whole survey).
    const QString flight = qEnvironmentVariable("BORESIGHT_STUDIO_TEST_FLIGHT");
    if (flight.isEmpty()) {
      model->OpenDemo();
    } else {
      window_->OpenPath(flight);
    }
    load_ok_ = WaitUntil([&] { return model->busy(); }, 5000) &&
               WaitUntil([&] { return Idle(model); }, 600000) && model->has_flight();
    // The automatic plane detection after loading.
    planes_ok_ =
        load_ok_ && WaitUntil([&] { return Idle(model); }, 60000) && model->planes() != nullptr;
    if (planes_ok_) {
      std::printf(
          "flight: open to drawn cloud %.1f s (%zu points kept, %zu lines), detect %.1f s\n",
          model->flight()->seconds, model->flight()->raw_points, model->flight()->clouds->size(),
          model->planes()->seconds);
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
  ::testing::AssertionResult RunCalibrationToEnd(int timeout_ms = 120000) {
    bool finished = false;
    QObject guard;  // disconnects the lambda when this scope ends
    QObject::connect(model(), &FlightSessionModel::calibrationFinished, &guard,
                     [&] { finished = true; });
    model()->RunCalibration();
    if (!WaitUntil([&] { return Idle(model()); }, timeout_ms)) {
      return ::testing::AssertionFailure()
             << "the calibration did not end within " << timeout_ms / 1000 << " s";
    }
    if (!finished) {
      return ::testing::AssertionFailure()
             << "the calibration failed: " << window_->last_message().toStdString();
    }
    return ::testing::AssertionSuccess();
  }

  // Waits for the window to be idle and calibrates unless a usable result is already there.
  ::testing::AssertionResult HasUsableCalibration() {
    if (!WaitUntil([&] { return Idle(model()); }, 60000)) {
      return ::testing::AssertionFailure() << "the window did not become idle within 60 s";
    }
    if (model()->result() != nullptr && model()->result()->usable) {
      return ::testing::AssertionSuccess();
    }
    return RunCalibrationToEnd();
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
  const QImage image_before = view->vtk_widget()->GrabFramebuffer();
  const Extrinsics extrinsics_before = model()->extrinsics();

  SliderSpin* yaw = window_->tuning_panel()->extrinsic_slider(2);
  QSlider* slider = yaw->slider();
  slider->setValue(slider->value() + slider->maximum() / 10);  // +1 deg of yaw (10 deg span)
  EXPECT_NEAR(model()->extrinsics().yaw_deg, extrinsics_before.yaw_deg + 1.0, 0.02);
  // The whole cloud moves (at once, or after a preview once the slider rests) and is drawn.
  ASSERT_TRUE(WaitUntil(
      [&] {
        return !model()->preview_pending() && !view->showing_preview() &&
               window_->tuning_panel()->redraw_time_text().startsWith("moved");
      },
      3000))
      << window_->tuning_panel()->redraw_time_text().toStdString();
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

// Two million points drawn (the issue's display budget). A move of the whole cloud is
// measured and printed for the notes. A slider move draws a thinned preview first when the
// whole move took longer than the preview budget (a slow machine); the budget is set below
// the measured move here so that the preview is exercised: it must cost less than the whole
// redraw and put its points where the whole cloud goes, and the whole cloud follows once the
// slider rests.
TEST_F(StudioTest, ExtrinsicSliderPreviewsTwoMillionPointsAndThenDrawsThemAll) {
  CloudView* view = window_->cloud_view();
  // No detection after the moves: its new plane colours would redraw the cloud in between.
  model()->SetAutoDetect(false);
  struct RestoreAutoDetect {
    FlightSessionModel* model;
    ~RestoreAutoDetect() { model->SetAutoDetect(true); }
  } restore{model()};
  QAction* draw_2m = window_->findChild<QAction*>("drawPoints2000000");
  QAction* draw_300k = window_->findChild<QAction*>("drawPoints300000");
  ASSERT_NE(draw_2m, nullptr);
  ASSERT_NE(draw_300k, nullptr);
  EXPECT_TRUE(draw_300k->isChecked());
  draw_2m->trigger();
  ASSERT_EQ(model()->max_display_points(), 2000000u);
  ASSERT_TRUE(WaitUntil([&] { return view->drawn_points() > 1000000u; }, 10000))
      << view->drawn_points() << " points drawn";

  struct Draw {
    bool preview;
    std::size_t points;
    double ms;
  };
  std::vector<Draw> draws;
  QObject guard;
  QObject::connect(view->vtk_widget(), &VtkViewWidget::rendered, &guard, [&] {
    draws.push_back({view->showing_preview(),
                     view->showing_preview() ? view->preview_points() : view->drawn_points(),
                     view->vtk_widget()->last_render_ms()});
  });
  // A programmatic move (not a slider edit) moves the whole cloud at once.
  Extrinsics moved = model()->extrinsics();
  moved.roll_deg += 0.2;
  model()->SetExtrinsics(moved);
  ASSERT_TRUE(WaitUntil([&] { return !draws.empty(); }, 5000));
  ASSERT_FALSE(draws.back().preview);
  const double full_ms = model()->last_georeference_ms() + draws.back().ms;
  const std::size_t stride = model()->preview_stride();
  std::printf("2M budget: moved %zu points in %.1f ms (georeferencing %.1f + drawing %.1f)\n",
              view->drawn_points(), full_ms, model()->last_georeference_ms(), draws.back().ms);
  // The stride fits the measured cost into the budget (within one: another draw, e.g. of
  // planes found meanwhile, may have been measured last).
  const double expected_stride =
      std::max(1.0, std::ceil(full_ms / FlightSessionModel::kPreviewBudgetMs));
  EXPECT_NEAR(static_cast<double>(stride), expected_stride, 1.0);
  if (full_ms > 2 * FlightSessionModel::kPreviewBudgetMs) {
    EXPECT_GT(stride, 1u);
  }

  // A budget of a quarter of the measured move: a preview of about 1 point in 4.
  struct RestoreBudget {
    FlightSessionModel* model;
    ~RestoreBudget() { model->SetPreviewBudgetMs(FlightSessionModel::kPreviewBudgetMs); }
  } restore_budget{model()};
  model()->SetPreviewBudgetMs(std::max(0.5, full_ms / 4));
  draws.clear();
  SliderSpin* yaw = window_->tuning_panel()->extrinsic_slider(2);
  QSlider* slider = yaw->slider();
  const std::size_t edit_stride = model()->preview_stride();  // what the edit will use
  slider->setValue(slider->value() + slider->maximum() / 10);
  ASSERT_TRUE(WaitUntil(
      [&] { return !draws.empty() && !draws.back().preview && !model()->preview_pending(); },
      10000));
  // The whole cloud at the new extrinsics, drawn last.
  const std::vector<Eigen::Vector3f> expected = model()->DisplayPositions(model()->extrinsics());
  ASSERT_EQ(view->cloud().points_m.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); i += 1009) {
    ASSERT_EQ(view->cloud().points_m[i], expected[i]) << i;
  }
  EXPECT_TRUE(window_->tuning_panel()->redraw_time_text().startsWith("moved"));
  ASSERT_GT(edit_stride, 1u);
  ASSERT_GE(draws.size(), 2u);
  EXPECT_TRUE(draws.front().preview);
  const double preview_ms = model()->last_preview_georeference_ms() + draws.front().ms;
  std::printf(
      "2M budget: preview of %zu points (1 in %zu) in %.1f ms (georeferencing %.1f + "
      "drawing %.1f)\n",
      draws.front().points, edit_stride, preview_ms, model()->last_preview_georeference_ms(),
      draws.front().ms);
  EXPECT_LT(preview_ms, full_ms);
  const std::size_t lines = model()->flight()->clouds->size();
  EXPECT_LE(draws.front().points, expected.size() / edit_stride + lines);
  EXPECT_GE(draws.front().points + lines, expected.size() / edit_stride);
  // The preview's points sit where the whole cloud's same points went.
  const std::vector<std::uint32_t>& index = model()->preview_display_index();
  const std::vector<Eigen::Vector3f>& preview = model()->preview_positions();
  ASSERT_EQ(index.size(), preview.size());
  for (std::size_t i = 0; i < index.size(); i += 101) {
    ASSERT_LT(index[i], expected.size());
    ASSERT_EQ(preview[i], expected[index[i]]) << i;
  }

  model()->ResetExtrinsics();
  draw_300k->trigger();
  ASSERT_EQ(model()->max_display_points(), 300000u);
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
}

TEST_F(StudioTest, ClickingALineInTheChartSelectsItInThe3DView) {
  const FlightLine& line = model()->flight()->segmentation.lines.at(1);
  HeadingChart* chart = window_->heading_chart();
  window_->tabs()->setCurrentWidget(chart);
  Pump(100);
  const double start = model()->flight()->trajectory.start_time_gps_sow;
  const double mid_s = 0.5 * (line.begin_time_gps_sow + line.end_time_gps_sow) - start;
  const double mid_heading = 0.5 * (chart->heading_axis_min() + chart->heading_axis_max());
  const QPointF at = chart->chart()->mapToPosition(QPointF(mid_s, mid_heading));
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

// The first decision, taken on a beam group's plane (what Detect planes shows by default),
// sticks: the planes are detected again per whole line (manual decisions name planes of whole
// lines, as the calibration uses them) and the decision is applied to the whole-line plane
// that covers the picked one; the next run is given it and its first round drops that plane.
TEST_F(StudioTest, FirstManualDecisionSticksAndTheNextRunExcludesThePlane) {
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  // Default options: planes per beam group, as the calibration's first round finds them.
  ASSERT_TRUE(model()->planes()->beam_split);
  ASSERT_FALSE(model()->association().groups.empty()) << window_->last_message().toStdString();
  std::vector<int> associated;
  for (const PlaneGroup& group : model()->association().groups) {
    for (const PlaneRef& member : group.members) associated.push_back(model()->PlaneOfRef(member));
  }
  const int picked = FirstCoveredBeamPlane(model(), associated);
  ASSERT_GE(picked, 0);
  model()->SelectPlane(picked);
  const DetectedPlane beam_plane = model()->planes()->planes[picked];
  const int flight_line = model()->planes()->FlightLineOf(beam_plane.line_id);
  window_->plane_panel()->ExcludeSelectedPlane();
  EXPECT_EQ(model()->pending_decision_count(), 1);
  EXPECT_EQ(model()->job(), FlightSessionModel::Job::kDetecting);
  // Run calibration at once, as a user would: it starts once the decision is applied, and is
  // given it.
  ASSERT_TRUE(RunCalibrationToEnd());
  ASSERT_FALSE(model()->planes()->beam_split);
  EXPECT_EQ(model()->planes()->beam_groups, 1);
  EXPECT_EQ(model()->pending_decision_count(), 0);
  ASSERT_EQ(model()->manual().excluded.size(), 1u) << window_->last_message().toStdString();
  EXPECT_TRUE(model()->manual().groups.empty());
  EXPECT_EQ(model()->last_run_manual().excluded, model()->manual().excluded);
  const PlaneRef excluded = model()->manual().excluded.front();
  EXPECT_EQ(excluded.line_id, flight_line);
  const int whole = model()->PlaneOfRef(excluded);
  ASSERT_GE(whole, 0);
  const DetectedPlane& whole_plane = model()->planes()->planes[whole];
  // The same surface: parallel, and through the picked plane's centroid within the
  // first round's (wide) distance threshold.
  EXPECT_LT(NormalAngleDeg(whole_plane, beam_plane), 3.0);
  EXPECT_LE(std::abs(whole_plane.SignedDistance(beam_plane.centroid_in_local_m)),
            model()->planes()->detection.distance_threshold_m);
  EXPECT_EQ(model()->GroupOfPlane(whole), -1);
  const auto& dropped = model()->association().dropped;
  EXPECT_NE(std::find(dropped.begin(), dropped.end(), excluded), dropped.end());
  EXPECT_EQ(model()->selected_plane(), whole);  // shown picked among the new planes
  // The same decision as the core's association with the same thresholds.
  const PlaneSet* planes = model()->planes();
  const AssociationResult core =
      AssociatePlanes(planes->planes, planes->association_options, model()->manual(),
                      planes->association_flight_line_of);
  EXPECT_EQ(core.groups.size(), model()->association().groups.size());
  const AssociationResult automatic = AssociatePlanes(planes->planes, planes->association_options,
                                                      {}, planes->association_flight_line_of);

  // The run's first round (whole lines, as here) ended with the groups shown here, without
  // the plane.
  const CalibrationResult* result = model()->result();
  ASSERT_FALSE(result->history.empty());
  std::printf("excluded plane %d of line %d: first round %zu planes, %zu groups (%zu without)\n",
              excluded.plane_index, excluded.line_id, result->history.front().planes_detected,
              result->history.front().groups, automatic.groups.size());
  EXPECT_EQ(result->history.front().planes_detected, planes->planes.size());
  EXPECT_EQ(result->history.front().groups, model()->association().groups.size());

  // Without manual decisions, back to beam groups.
  model()->ClearManualAssociations();
  EXPECT_TRUE(model()->manual().empty());
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  EXPECT_TRUE(model()->planes()->beam_split);
  EXPECT_FALSE(model()->association().groups.empty());
}

TEST_F(StudioTest, CalibrationRunsToTheEndAndShowsTheCoreResult) {
  ConvergenceChart* chart = window_->convergence_chart();
  const int repaints_before = chart->repaint_count();  // of earlier runs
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
  EXPECT_LE(chart->repaint_count() - repaints_before, iterations_seen);

  // The results panel shows exactly what the core returned.
  ResultsPanel* panel = window_->results_panel();
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(panel->CellText(i, ResultsPanel::kEstimate).toStdString(),
              FormatValue(i, result->estimate[i]).toStdString());
    EXPECT_EQ(panel->CellText(i, ResultsPanel::kInitial).toStdString(),
              FormatValue(i, result->initial[i]).toStdString());
    EXPECT_FALSE(panel->CellText(i, ResultsPanel::kVerdict).isEmpty());
  }
  std::printf("%s\n", result->BriefReport().c_str());

  // The app calibrated what `boresight calibrate` calibrates: the core's engine on the whole
  // recording (PrepareFlightFile + CalibratePreparedFlight, which CalibrateFlightFile chains),
  // so the numbers, their sigma and the QA figures agree.
  const PreparedFlight prepared = PrepareFlightFile(model()->flight()->manifest_path.toStdString(),
                                                    model()->options(), LoadFlightOptions{});
  EXPECT_EQ(prepared.load.points_kept, model()->flight()->raw_points);
  const CalibrationResult cli = CalibratePreparedFlight(
      prepared, result->initial, model()->options(), model()->last_run_manual());
  ASSERT_EQ(cli.usable, result->usable);
  ASSERT_EQ(cli.history.size(), result->history.size());
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(cli.estimate[i], result->estimate[i], 1e-9) << i;
    EXPECT_NEAR(std::sqrt(cli.solve.covariance(i, i)), std::sqrt(result->solve.covariance(i, i)),
                1e-9)
        << i;
  }
  EXPECT_NEAR(cli.lidar_time_offset_s, result->lidar_time_offset_s, 1e-12);
  ASSERT_EQ(cli.line_pairs.size(), result->line_pairs.size());
  for (std::size_t k = 0; k < cli.line_pairs.size(); ++k) {
    EXPECT_NEAR(cli.line_pairs[k].mean_before_m, result->line_pairs[k].mean_before_m, 1e-9) << k;
    EXPECT_NEAR(cli.line_pairs[k].mean_after_m, result->line_pairs[k].mean_after_m, 1e-9) << k;
  }
}

// File > Export points writes what `boresight export` writes: one LAS 1.4 file per flight
// line, georeferenced with the calibrated extrinsics, the line id as point source id.
TEST_F(StudioTest, ExportPointsWritesOneLasFilePerLine) {
  ASSERT_TRUE(HasUsableCalibration());
  const QString dir = WorkPath("exported_points");
  QDir(dir).removeRecursively();
  QString report;
  QObject guard;
  QObject::connect(model(), &FlightSessionModel::pointsExported, &guard,
                   [&](const QString& text) { report = text; });
  model()->ExportPoints(dir, QStringLiteral("las"));
  EXPECT_EQ(model()->job(), FlightSessionModel::Job::kExporting);
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 120000));
  ASSERT_FALSE(report.isEmpty()) << window_->last_message().toStdString();
  const QStringList files =
      QDir(dir).entryList({QStringLiteral("line_*.las")}, QDir::Files, QDir::Name);
  ASSERT_EQ(files.size(), static_cast<int>(model()->flight()->prepared->lines.size()))
      << report.toStdString();
  std::uint64_t points = 0;
  for (const QString& name : files) {
    LasHeader header;
    const std::vector<LasPoint> read =
        ReadLasPoints(QDir(dir).filePath(name).toStdString(), &header);
    EXPECT_EQ(header.version_minor, 4) << name.toStdString();
    EXPECT_EQ(header.point_format, 6) << name.toStdString();
    ASSERT_FALSE(read.empty()) << name.toStdString();
    const int line = name.mid(5, 2).toInt();
    EXPECT_EQ(read.front().point_source_id, line) << name.toStdString();
    points += read.size();
  }
  EXPECT_GT(points, 1000000u);  // the demo's lines hold millions of returns
  // Nothing half-written is left.
  EXPECT_TRUE(
      QDir(dir).entryList({QStringLiteral(".*.tmp-*")}, QDir::Files | QDir::Hidden).isEmpty());
}

// Cancel during File > Export points: the export stops within 2 s and announces nothing; a
// line's file is either the previous one, untouched, or a complete new one; no temporary file
// is left, and files that are no flight line's stay as they were.
TEST_F(StudioTest, ExportCancelledLeavesNoPartialFile) {
  ASSERT_TRUE(HasUsableCalibration());
  const QString dir = WorkPath("cancelled_export");
  QDir(dir).removeRecursively();
  QDir().mkpath(dir);
  const QByteArray previous("the previous export's bytes");
  const std::size_t lines = model()->flight()->prepared->lines.size();
  auto write = [&](const QString& name) {
    QFile f(QDir(dir).filePath(name));
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write(previous);
  };
  for (const FlightLine& l : model()->flight()->prepared->lines) {
    write(QStringLiteral("line_%1.las").arg(l.id, 2, 10, QLatin1Char('0')));
  }
  write(QStringLiteral("notes.txt"));
  bool announced = false;
  QObject guard;
  QObject::connect(model(), &FlightSessionModel::pointsExported, &guard,
                   [&](const QString&) { announced = true; });
  auto temporaries = [&] {
    return QDir(dir).entryList({QStringLiteral(".*.tmp-*")}, QDir::Files | QDir::Hidden);
  };
  model()->ExportPoints(dir, QStringLiteral("las"));
  // Cancel while the first file is being written.
  ASSERT_TRUE(WaitUntil([&] { return !temporaries().isEmpty() || Idle(model()); }, 60000));
  ASSERT_TRUE(model()->busy()) << "the export ended before it could be cancelled";
  model()->Cancel();
  EXPECT_TRUE(Idle(model()));
  ASSERT_TRUE(WaitUntil([&] { return model()->last_worker_stop_ms() >= 0; }, 10000));
  EXPECT_LT(model()->last_worker_stop_ms(), 2000.0);
  Pump(500);
  EXPECT_FALSE(announced);
  EXPECT_TRUE(temporaries().isEmpty()) << temporaries().join(' ').toStdString();
  std::size_t untouched = 0;
  for (const QString& name :
       QDir(dir).entryList({QStringLiteral("line_*.las")}, QDir::Files, QDir::Name)) {
    QFile f(QDir(dir).filePath(name));
    ASSERT_TRUE(f.open(QIODevice::ReadOnly));
    if (f.readAll() == previous) {
      ++untouched;
      continue;
    }
    f.close();
    LasHeader header;
    EXPECT_FALSE(ReadLasPoints(QDir(dir).filePath(name).toStdString(), &header).empty())
        << name.toStdString() << " is neither the previous file nor a complete export";
  }
  EXPECT_GE(untouched, 1u);  // cancelled before the last line
  EXPECT_LE(untouched, lines);
  QFile notes(QDir(dir).filePath(QStringLiteral("notes.txt")));
  ASSERT_TRUE(notes.open(QIODevice::ReadOnly));
  EXPECT_EQ(notes.readAll(), previous);
  std::printf("export cancel: stopped after %.0f ms, %zu of %zu line files untouched\n",
              model()->last_worker_stop_ms(), untouched, lines);
}

// "Detect planes" finds what the calibration's first round finds: the core's DetectRoundPlanes
// (per beam group, first-round thresholds), mapped back to the flight lines for display.
TEST_F(StudioTest, DetectPlanesIsTheCalibrationsFirstRound) {
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  ASSERT_TRUE(model()->manual().empty());
  const PlaneSet* app = model()->planes();
  if (app == nullptr || !app->beam_split) {
    model()->RequestDetection();
    ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
    app = model()->planes();
  }
  ASSERT_NE(app, nullptr);
  const std::vector<LineCloud>& clouds = *model()->flight()->clouds;
  const RoundPlanes core = DetectRoundPlanes(clouds, app->extrinsics, model()->options(), 0);
  ASSERT_TRUE(core.beam_split);
  EXPECT_TRUE(app->beam_split);
  EXPECT_EQ(app->beam_groups, model()->options().beam_groups);
  EXPECT_DOUBLE_EQ(
      app->detection.distance_threshold_m,
      model()->options().planes.distance_threshold_m * model()->options().initial_detection_factor);
  EXPECT_EQ(app->flight_line_of, core.split.flight_line_of);
  ASSERT_EQ(app->planes.size(), core.planes.size());
  ASSERT_FALSE(core.planes.empty());
  for (std::size_t p = 0; p < core.planes.size(); ++p) {
    EXPECT_EQ(app->planes[p].line_id, core.planes[p].line_id) << p;
    EXPECT_EQ(app->planes[p].plane_index, core.planes[p].plane_index) << p;
    EXPECT_EQ(app->planes[p].point_indices, core.planes[p].point_indices) << p;
    EXPECT_LT((app->planes[p].normal_in_local - core.planes[p].normal_in_local).norm(), 1e-12);
    EXPECT_DOUBLE_EQ(app->planes[p].offset_m, core.planes[p].offset_m) << p;
  }
  ASSERT_EQ(model()->association().groups.size(), core.association.groups.size());
  for (std::size_t g = 0; g < core.association.groups.size(); ++g) {
    EXPECT_EQ(model()->association().groups[g].members, core.association.groups[g].members) << g;
  }
  // Plane points index their flight line's cloud (the 3D view marks those), each in the
  // plane's beam group.
  const BeamSplit& split = core.split;
  EXPECT_EQ(app->beam_group_of, split.beam_group_of);
  EXPECT_EQ(app->association_flight_line_of, core.association_flight_line_of);
  // Every group holds planes of two flight lines or more (beam groups of one line are not
  // enough).
  ASSERT_TRUE(model()->options().split_groups_count_flight_lines);
  for (const PlaneGroup& g : model()->association().groups) {
    std::set<int> flight_lines;
    for (const PlaneRef& m : g.members) flight_lines.insert(app->FlightLineOf(m.line_id));
    EXPECT_GE(flight_lines.size(), 2u) << g.id;
  }
  for (std::size_t p = 0; p < app->planes.size(); p += 3) {
    const DetectedPlane& plane = app->planes[p];
    const std::size_t id = static_cast<std::size_t>(plane.line_id);
    ASSERT_LT(id, split.size());
    const LineCloud& line = clouds.at(split.cloud_of[id]);
    ASSERT_EQ(line.line.id, app->FlightLineOf(plane.line_id));
    for (std::size_t k = 0; k < plane.point_indices.size(); k += 17) {
      const PosedPoint& point = line.points.at(plane.point_indices[k]);
      EXPECT_EQ(split.group_of_laser.at(point.laser_id), app->beam_group_of[id]);
    }
  }
  int marked = 0;
  for (int id : model()->display_cloud().plane_id) marked += id >= 0 ? 1 : 0;
  EXPECT_GT(marked, 1000);
  // A picked plane names its flight line, not the sub-cloud.
  model()->SelectPlane(0);
  EXPECT_EQ(model()->selected_line(), core.FlightLineOf(core.planes[0].line_id));
  model()->SelectPlane(-1);
  model()->SelectLine(-1);

  // The run's first round detected and associated the same (same extrinsics and options).
  if (model()->result() == nullptr) {
    ASSERT_TRUE(RunCalibrationToEnd());
  }
  const CalibrationResult* result = model()->result();
  ASSERT_FALSE(result->history.empty());
  for (int i = 0; i < 6; ++i) ASSERT_EQ(result->initial[i], model()->extrinsics()[i]) << i;
  EXPECT_EQ(result->history.front().planes_detected, core.planes.size());
  EXPECT_EQ(result->history.front().groups, core.association.groups.size());
  // The app's provenance record is the core's.
  const std::vector<InputFile> inputs = FlightInputs(
      LoadFlightWithoutPoints(model()->flight()->manifest_path.toStdString(), LoadFlightOptions{}));
  ASSERT_EQ(model()->flight()->inputs.size(), inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    EXPECT_EQ(model()->flight()->inputs[i].role, inputs[i].role);
    EXPECT_EQ(model()->flight()->inputs[i].sha256, inputs[i].sha256);
  }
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

// Cancel while the flight loads and while planes are detected: the GUI is idle at once, the
// worker stops within a second, nothing of the cancelled job arrives, and a cancelled
// detection keeps the loaded flight.
TEST_F(StudioTest, CancelDuringLoadingAndDetection) {
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  MainWindow second;
  PrepareSecondWindow(&second);
  FlightSessionModel* m = second.model();
  // A fit of the ground plane or the posing of a batch is not interrupted, and a detection
  // queued behind the strip QA's maps waits for them: up to 1.5 s here.
  constexpr double kStopMs = 2000.0;

  second.OpenPath(model()->manifest_path());
  ASSERT_EQ(m->job(), FlightSessionModel::Job::kLoading);
  Pump(200);
  // (A GUI thread starved for seconds can see the load end, and the detection start, first.)
  ASSERT_EQ(m->job(), FlightSessionModel::Job::kLoading)
      << "the flight loaded before it could be cancelled";
  m->Cancel();
  EXPECT_TRUE(Idle(m));
  ASSERT_TRUE(WaitUntil([&] { return m->last_worker_stop_ms() >= 0; }, 10000));
  const double loading_stop_ms = m->last_worker_stop_ms();
  EXPECT_LT(loading_stop_ms, kStopMs);
  Pump(500);
  EXPECT_FALSE(m->has_flight());  // the cancelled load never arrives

  second.OpenPath(model()->manifest_path());
  ASSERT_TRUE(WaitUntil([&] { return m->job() == FlightSessionModel::Job::kDetecting; }, 120000))
      << second.last_message().toStdString();
  ASSERT_TRUE(m->has_flight());
  Pump(100);
  ASSERT_TRUE(m->busy()) << "the detection ended before it could be cancelled";
  m->Cancel();
  EXPECT_TRUE(Idle(m));
  ASSERT_TRUE(WaitUntil([&] { return m->last_worker_stop_ms() >= 0; }, 10000));
  EXPECT_LT(m->last_worker_stop_ms(), kStopMs);
  Pump(500);
  EXPECT_TRUE(m->has_flight());
  EXPECT_EQ(m->planes(), nullptr);  // the cancelled detection never arrives
  std::printf("cancel: loading stopped after %.0f ms, detection after %.0f ms\n", loading_stop_ms,
              m->last_worker_stop_ms());
}

// Closing the window with manual decisions not saved in a session asks first: Cancel keeps the
// window open, Save writes the session (with the decision) and then closes.
TEST_F(StudioTest, ClosingWithUnsavedDecisionsAsksFirst) {
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  MainWindow second;
  PrepareSecondWindow(&second);
  second.OpenPath(model()->manifest_path());
  FlightSessionModel* m = second.model();
  ASSERT_TRUE(WaitUntil([&] { return m->busy(); }, 2000));
  ASSERT_TRUE(WaitUntil([&] { return Idle(m) && m->planes() != nullptr; }, 120000))
      << second.last_message().toStdString();
  EXPECT_FALSE(m->has_unsaved_decisions());
  ASSERT_TRUE(m->planes()->beam_split);
  std::vector<int> all(m->planes()->planes.size());
  std::iota(all.begin(), all.end(), 0);
  const int picked = FirstCoveredBeamPlane(m, all);
  ASSERT_GE(picked, 0);
  m->ExcludePlane(picked);
  EXPECT_TRUE(m->has_unsaved_decisions());  // pending until the planes of whole lines exist
  ASSERT_TRUE(WaitUntil([&] { return Idle(m) && !m->planes()->beam_split; }, 120000));
  ASSERT_EQ(m->manual().excluded.size(), 1u) << second.last_message().toStdString();
  EXPECT_TRUE(m->has_unsaved_decisions());

  second.SetUnsavedDecisionsAnswer(QMessageBox::Cancel);
  EXPECT_FALSE(second.close());
  EXPECT_TRUE(second.isVisible());

  const QString path = WorkPath("closing.bsession.json");
  QFile::remove(path);
  second.SetUnsavedDecisionsAnswer(QMessageBox::Save, path);
  EXPECT_TRUE(second.close());
  EXPECT_FALSE(m->has_unsaved_decisions());
  ASSERT_TRUE(QFile::exists(path));
  const SessionFile saved = ReadSessionFile(path);
  ASSERT_EQ(saved.manual.excluded.size(), 1u);
  EXPECT_EQ(saved.manual.excluded.front(), m->manual().excluded.front());
}

TEST_F(StudioTest, ExportedCalibrationReadsBackWithTheCoreReader) {
  if (model()->result() == nullptr) {
    ASSERT_TRUE(RunCalibrationToEnd());
  }
  const CalibrationResult* result = model()->result();
  const QString path = WorkPath("exported_calibration.yaml");
  QFile::remove(path);
  // The demo flight calibrates (an unusable run is itself a failure; that no file is written
  // for one is CalibrationIo.NothingIsWrittenForAFailedRun's).
  ASSERT_TRUE(result->usable) << result->message;
  model()->ExportCalibration(path);
  const CalibrationFile file = ReadCalibrationYaml(path.toStdString());
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(file.body_from_lidar[i], result->estimate[i], 1e-6) << i;
    EXPECT_NEAR(file.initial_body_from_lidar[i], result->initial[i], 1e-6) << i;
  }
  EXPECT_FALSE(file.inputs.empty());  // provenance of the flight's files

  const QString report = WorkPath("report.html");
  window_->WriteReport(report);
  QFile html(report);
  ASSERT_TRUE(html.open(QIODevice::ReadOnly));
  const QByteArray text = html.readAll();
  EXPECT_TRUE(text.contains("data:image/png;base64,"));
  EXPECT_GE(text.count("<img"), 4);
  // What the calibration file records is in the report too: rounds, lines, inputs, times.
  EXPECT_TRUE(text.contains("<h2>Rounds</h2>"));
  EXPECT_TRUE(text.contains("<h2>Flight lines</h2>"));
  ASSERT_FALSE(result->inputs.empty());
  EXPECT_TRUE(text.contains(QByteArray::fromStdString(result->inputs.front().sha256)));
  EXPECT_TRUE(text.contains("<h2>Run time</h2>"));
}

// Save, reopen in a new window: everything of the last result comes back, so exports work at
// once and give the same files, and the panels and the chart show the same.
TEST_F(StudioTest, SessionSavesAndReopensWithTheFullResult) {
  if (model()->result() == nullptr) {
    ASSERT_TRUE(RunCalibrationToEnd());
  }
  const std::shared_ptr<const CalibrationResult> original = model()->shared_result();
  // The demo flight calibrates: an unusable run is itself a failure.
  ASSERT_TRUE(original->usable) << original->message;
  ASSERT_NE(model()->solver_trace(), nullptr);
  const std::size_t trace_size = model()->solver_trace()->size();
  const int chart_points = window_->convergence_chart()->plotted_cost_points();
  const int chart_rounds = window_->convergence_chart()->plotted_rounds();
  EXPECT_EQ(chart_points, static_cast<int>(trace_size));
  EXPECT_GT(chart_rounds, 0);
  QStringList cells;
  for (int i = 0; i < 6; ++i) {
    for (int c = 0; c < ResultsPanel::kColumnCount; ++c) {
      cells << window_->results_panel()->CellText(i, c);
    }
  }
  const QString details = window_->results_panel()->details_text();

  // Distinct values to find again.
  PipelineOptions options = model()->options();
  options.planes.distance_threshold_m = 0.081;
  model()->SetOptions(options);
  Extrinsics extrinsics = model()->extrinsics();
  extrinsics.z_m += 0.03;
  model()->SetExtrinsics(extrinsics);
  ASSERT_TRUE(model()->planes()->beam_split);
  ASSERT_FALSE(model()->planes()->planes.empty());
  std::vector<int> all(model()->planes()->planes.size());
  std::iota(all.begin(), all.end(), 0);
  const int picked = FirstCoveredBeamPlane(model(), all);
  ASSERT_GE(picked, 0);
  model()->ExcludePlane(picked);  // on beam groups: applied once detected per whole line
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  ASSERT_FALSE(model()->planes()->beam_split);
  ASSERT_EQ(model()->manual().excluded.size(), 1u) << window_->last_message().toStdString();
  const PlaneRef excluded = model()->manual().excluded.front();

  const QString path = WorkPath("saved.bsession.json");
  model()->SaveSession(path);
  const SessionFile file = ReadSessionFile(path);
  EXPECT_EQ(file.manifest_path, model()->manifest_path());
  EXPECT_FALSE(file.result_is_summary);
  // The file holds the whole result: the core's own report of it is the same, byte for byte.
  ASSERT_NE(file.result, nullptr);
  EXPECT_EQ(CalibrationReportJson(*file.result), CalibrationReportJson(*original));
  EXPECT_EQ(CalibrationToYaml(*file.result), CalibrationToYaml(*original));
  EXPECT_EQ(file.result->BriefReport(), original->BriefReport());
  ASSERT_NE(file.trace, nullptr);
  EXPECT_EQ(file.trace->size(), trace_size);
  // Writing it again gives the same file.
  EXPECT_EQ(SessionToJson(file), ReadWholeFile(path.toStdString()));

  // Reopen in a fresh window, as a user would after a restart.
  MainWindow reopened;
  reopened.SetShowMessageBoxes(false);
  reopened.model()->SetDemoSimulation(SmallDemo(), "test-demo");
  reopened.model()->SetOptions(TestOptions());
  reopened.resize(1270, 980);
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
  EXPECT_FALSE(m->planes()->beam_split);  // manual decisions: whole lines
  const int reopened_plane = m->PlaneOfRef(excluded);
  EXPECT_GE(reopened_plane, 0);
  EXPECT_EQ(m->GroupOfPlane(reopened_plane), -1);
  ASSERT_NE(m->result(), nullptr);
  EXPECT_FALSE(m->result_is_summary());
  EXPECT_TRUE(ChangedInputs(m->result()->inputs, m->flight()->inputs).empty());
  EXPECT_FALSE(reopened.last_message().contains("files changed"))
      << reopened.last_message().toStdString();

  // The results panel and the convergence chart show the same as before saving.
  QStringList reopened_cells;
  for (int i = 0; i < 6; ++i) {
    for (int c = 0; c < ResultsPanel::kColumnCount; ++c) {
      reopened_cells << reopened.results_panel()->CellText(i, c);
    }
  }
  EXPECT_EQ(reopened_cells, cells);
  EXPECT_EQ(reopened.results_panel()->details_text(), details);
  EXPECT_EQ(reopened.convergence_chart()->plotted_cost_points(), chart_points);
  EXPECT_EQ(reopened.convergence_chart()->plotted_rounds(), chart_rounds);

  // Export at once, without a new run; the core reader finds every value of the run.
  const QString yaml = WorkPath("reopened_calibration.yaml");
  QFile::remove(yaml);
  m->ExportCalibration(yaml);
  const CalibrationFile read = ReadCalibrationYaml(yaml.toStdString());
  const auto sigma = original->solve.Sigma();
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(read.body_from_lidar[i], original->estimate[i],
                YamlTolerance(original->estimate[i]))
        << i;
    EXPECT_NEAR(read.initial_body_from_lidar[i], original->initial[i],
                YamlTolerance(original->initial[i]))
        << i;
    if (std::isfinite(sigma[i])) {
      EXPECT_NEAR(read.sigma[i], sigma[i], YamlTolerance(sigma[i])) << i;
    } else {
      EXPECT_FALSE(std::isfinite(read.sigma[i])) << i;
    }
    EXPECT_EQ(read.determined[i], original->solve.observability.parameters[i].determined) << i;
    EXPECT_EQ(read.fixed[i], original->options.solver.fixed[i]) << i;
    for (int j = 0; j < 6; ++j) {
      EXPECT_NEAR(read.correlation(i, j), original->solve.correlation(i, j),
                  YamlTolerance(original->solve.correlation(i, j)))
          << i << "," << j;
    }
  }
  EXPECT_EQ(read.flight_name, original->flight_name);
  EXPECT_EQ(read.software_version, original->software_version);
  EXPECT_EQ(PipelineOptionsToYaml(read.options), PipelineOptionsToYaml(original->options));
  ASSERT_EQ(read.inputs.size(), original->inputs.size());
  for (std::size_t i = 0; i < read.inputs.size(); ++i) {
    EXPECT_EQ(read.inputs[i].sha256, original->inputs[i].sha256);
    EXPECT_EQ(read.inputs[i].size_bytes, original->inputs[i].size_bytes);
  }
  EXPECT_EQ(ReadWholeFile(yaml.toStdString()), CalibrationToYaml(*original));

  const QString report = WorkPath("reopened_report.html");
  reopened.WriteReport(report);
  EXPECT_TRUE(QFile::exists(report));
  model()->ResetExtrinsics();
  model()->SetOptions(TestOptions());
  model()->ClearManualAssociations();  // detects again, per beam group, with these
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  EXPECT_TRUE(model()->planes()->beam_split);
}

TEST(SessionFileTest, ChangedInputsNamesTheFilesThatDiffer) {
  const std::vector<InputFile> recorded = {{"manifest", "/f/flight.yaml", 100, "aa"},
                                           {"lidar", "/f/lidar.pcap", 5000, "bb"},
                                           {"trajectory", "/f/sbet.out", 800, "cc"}};
  EXPECT_TRUE(ChangedInputs(recorded, recorded).empty());
  std::vector<InputFile> current = recorded;
  current[1].sha256 = "bx";  // same size, other content
  current[2].size_bytes = 801;
  EXPECT_EQ(ChangedInputs(recorded, current), (std::vector<std::string>{"lidar", "trajectory"}));
  current.erase(current.begin());  // the manifest is gone
  EXPECT_EQ(ChangedInputs(recorded, current).front(), "manifest");
}

// A session of the previous schema (version 1: a summary of the result) still opens; it says
// that exports need a new run and is not rewritten as if it were a full result.
TEST(SessionFileTest, VersionOneSummaryStillOpens) {
  const std::string v1 = R"({"format": "boresight-session", "version": 1,
    "manifest": "/flights/demo/flight.yaml",
    "options": {"planes.distance_threshold_m": "0.07"},
    "initial_extrinsics": {"roll_deg": 90, "pitch_deg": 0, "yaw_deg": 90,
                           "x_m": 0.05, "y_m": 0.02, "z_m": 0.12},
    "manual_associations": {"groups": [], "excluded": [{"line": 2, "plane": 0}], "splits": []},
    "last_result": {"usable": true, "message": "converged",
      "initial": {"roll_deg": 90, "pitch_deg": 0, "yaw_deg": 90, "x_m": 0.05, "y_m": 0.02,
                  "z_m": 0.12},
      "estimate": {"roll_deg": 90.1, "pitch_deg": 0.2, "yaw_deg": 90.3, "x_m": 0.06,
                   "y_m": 0.03, "z_m": 0.1},
      "sigma": {"roll_deg": 0.004, "pitch_deg": 0.003, "yaw_deg": 0.006, "x_m": 0.002,
                "y_m": 0.001, "z_m": -1},
      "determined": {"roll_deg": true, "pitch_deg": true, "yaw_deg": true, "x_m": true,
                     "y_m": true, "z_m": false},
      "advice": {"roll_deg": "", "pitch_deg": "", "yaw_deg": "", "x_m": "", "y_m": "",
                 "z_m": "fly a second height"},
      "rms_before_m": 0.05, "rms_after_m": 0.02, "sigma0_m": 0.02, "points": 1234,
      "groups": 12}})";
  const SessionFile session = SessionFromJson(v1, "old.bsession.json");
  EXPECT_TRUE(session.result_is_summary);
  ASSERT_NE(session.result, nullptr);
  EXPECT_DOUBLE_EQ(session.result->estimate.yaw_deg, 90.3);
  EXPECT_FALSE(std::isfinite(session.result->solve.Sigma()[5]));
  EXPECT_FALSE(session.result->solve.observability.parameters[5].determined);
  EXPECT_EQ(session.manual.excluded.size(), 1u);
  EXPECT_EQ(session.trace, nullptr);
  // Saved again, it keeps the settings but not the summary as a result.
  const SessionFile again = SessionFromJson(SessionToJson(session), "again.bsession.json");
  EXPECT_EQ(again.result, nullptr);
  EXPECT_DOUBLE_EQ(again.initial.z_m, 0.12);

  // Newer versions and broken full results are refused with the file and key named.
  try {
    SessionFromJson(R"({"format": "boresight-session", "version": 99, "manifest": "x"})",
                    "new.bsession.json");
    ADD_FAILURE() << "version 99 was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("new.bsession.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("99"), std::string::npos) << e.what();
  }
  try {
    SessionFromJson(R"({"format": "boresight-session", "version": 2, "manifest": "x",
      "options": {}, "initial_extrinsics": {"roll_deg": 0, "pitch_deg": 0, "yaw_deg": 0,
      "x_m": 0, "y_m": 0, "z_m": 0}, "last_result": {"usable": true}})",
                    "cut.bsession.json");
    ADD_FAILURE() << "a cut result was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.bsession.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("last_result.message"), std::string::npos) << e.what();
  }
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
// With BORESIGHT_README_SCREENSHOTS set in the environment, planes and calibration use the
// default pipeline options, as a user's run would (the README's captures; 30-60 s more).
TEST_F(StudioTest, ScreenshotsOfTheMainStatesAreNotBlank) {
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  if (qEnvironmentVariableIsSet("BORESIGHT_README_SCREENSHOTS")) {
    model()->SetOptions(PipelineOptions());
    model()->ResetExtrinsics();
    model()->RequestDetection();
    ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
    ASSERT_TRUE(RunCalibrationToEnd(600000));
    std::printf("%s\n", model()->result()->BriefReport().c_str());
    for (const StageTiming& t : model()->result()->timings) {
      std::printf("  %s: %.1f s\n", t.stage.c_str(), t.seconds);
    }
  } else if (model()->result() == nullptr) {
    ASSERT_TRUE(RunCalibrationToEnd());  // a full convergence chart
  }
  ASSERT_GT(window_->convergence_chart()->plotted_cost_points(), 0);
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
      {"studio_profile.png",
       [&] {
         // Across the roof with the most points, down its slope (over the ridge).
         const DetectedPlane* roof = nullptr;
         for (const DetectedPlane& p : model()->planes()->planes) {
           const double up = std::abs(p.normal_in_local.z());
           if (up > 0.5 && up < 0.97 &&
               (roof == nullptr || p.point_indices.size() > roof->point_indices.size())) {
             roof = &p;
           }
         }
         ProfileSection section = model()->strip_qa()->DefaultSection();
         if (roof != nullptr) {
           const Eigen::Vector2d down = roof->normal_in_local.head<2>().normalized();
           section.a_m = roof->centroid_in_local_m.head<2>() - 12.0 * down;
           section.b_m = roof->centroid_in_local_m.head<2>() + 12.0 * down;
           section.width_m = 1.0;
         }
         window_->profile_view()->ApplySection(section);
         ASSERT_TRUE(WaitUntil([&] { return !model()->strip_qa()->busy(); }, 60000));
         window_->SetColorMode(int(ColorMode::kFlightLine));
         window_->ShowCalibratedCloud(true);
         window_->tabs()->setCurrentWidget(window_->profile_view());
       }},
      {"studio_difference_map_before.png",
       [&] {
         ASSERT_TRUE(WaitUntil([&] { return !model()->strip_qa()->busy(); }, 60000));
         window_->ShowCalibratedCloud(false);
         window_->tabs()->setCurrentWidget(window_->difference_map_view());
         window_->difference_map_view()->ShowCalibrated(false);
       }},
      {"studio_difference_map_after.png",
       [&] {
         window_->ShowCalibratedCloud(true);
         window_->difference_map_view()->ShowCalibrated(true);
         const StripDifferenceMap* before = window_->difference_map_view()->map(false);
         const StripDifferenceMap* after = window_->difference_map_view()->map(true);
         ASSERT_NE(after, nullptr);
         std::printf(
             "difference map (%.2f m cells): before RMS %.2f cm over %zu cells, after "
             "RMS %.2f cm over %zu cells (%.2f s for both)\n",
             before->cell_size_m, before->rms_m * 100, before->cells.size(), after->rms_m * 100,
             after->cells.size(), model()->strip_qa()->last_map_seconds());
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
