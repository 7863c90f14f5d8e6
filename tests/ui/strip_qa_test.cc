// The profile and strip-difference map tabs on the demo flight under Xvfb: what they show is
// what the core computes (core/qa), the section is set by spin boxes or two clicks in the 3D
// view, and it is saved with the session. Each test sets up what it needs (any order).

#include <gtest/gtest.h>
#include <vtkCoordinate.h>
#include <vtkRenderer.h>

#include <QDir>
#include <QFile>
#include <QTabWidget>
#include <QTest>
#include <cmath>

#include "core/qa/profile.h"
#include "core/qa/strip_difference.h"
#include "core/util/error.h"
#include "tests/ui/gui_test_support.h"
#include "ui/charts/difference_map_view.h"
#include "ui/charts/profile_view.h"
#include "ui/main_window.h"
#include "ui/model/flight_session_model.h"
#include "ui/model/session_file.h"
#include "ui/model/strip_qa_model.h"
#include "ui/view3d/cloud_view.h"
#include "ui/view3d/vtk_view_widget.h"

namespace boresight::ui {
namespace {

using testing::EnsureApplication;
using testing::Pump;
using testing::WaitUntil;

bool Idle(FlightSessionModel* model) { return !model->busy() && !model->strip_qa()->busy(); }

class StripQaTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    qputenv("XDG_CACHE_HOME", QDir::current().filePath("cache").toUtf8());
    qputenv("XDG_CONFIG_HOME", QDir::current().filePath("config").toUtf8());
    EnsureApplication();
    window_ = new MainWindow();
    window_->SetShowMessageBoxes(false);
    window_->resize(1270, 980);
    window_->show();
    FlightSessionModel* model = window_->model();
    model->SetDemoSimulation(ScenarioOptions("demo"), "test-demo");
    model->SetAutoDetect(false);
    PipelineOptions options;
    options.max_outer_iterations = 2;
    options.solver.max_iterations = 25;
    model->SetOptions(options);
    model->OpenDemo();
    load_ok_ = WaitUntil([&] { return Idle(model); }, 180000) && model->has_flight();
  }
  static void TearDownTestSuite() {
    delete window_;
    window_ = nullptr;
  }
  void SetUp() override {
    ASSERT_TRUE(load_ok_) << "the demo flight did not load: "
                          << window_->last_message().toStdString();
  }
  FlightSessionModel* model() const { return window_->model(); }
  StripQaModel* qa() const { return model()->strip_qa(); }
  const std::vector<LineCloud>& clouds() const { return *model()->flight()->clouds; }

  ::testing::AssertionResult EnsureCalibration() {
    if (model()->result() == nullptr) {
      model()->RunCalibration();
      if (!WaitUntil([&] { return Idle(model()); }, 300000) || model()->result() == nullptr) {
        return ::testing::AssertionFailure()
               << "no calibration: " << window_->last_message().toStdString();
      }
    }
    if (!WaitUntil([&] { return Idle(model()); }, 60000)) {
      return ::testing::AssertionFailure() << "the strip QA did not finish";
    }
    return ::testing::AssertionSuccess();
  }

  static MainWindow* window_;
  static bool load_ok_;
};

MainWindow* StripQaTest::window_ = nullptr;
bool StripQaTest::load_ok_ = false;

// The profile tab draws exactly the core's slice (ExtractProfile on the same clouds and
// extrinsics), every point of it within half the width of the section, and the core's
// line-pair distances along it.
TEST_F(StripQaTest, ProfileSliceIsTheCoresSlice) {
  ProfileSection section = qa()->DefaultSection();
  section.width_m = 3.0;
  window_->tabs()->setCurrentWidget(window_->profile_view());
  window_->profile_view()->ApplySection(section);
  EXPECT_TRUE(qa()->section() == section);
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  ASSERT_NE(qa()->profile_initial(), nullptr);

  const Profile core = ExtractProfile(clouds(), model()->extrinsics().ToBodyFromLidar(), section,
                                      qa()->profile_options());
  ASSERT_GT(core.points_in_slice, 100u) << "the default section crosses no points";
  EXPECT_EQ(qa()->profile_initial()->points_in_slice, core.points_in_slice);
  EXPECT_EQ(window_->profile_view()->drawn_points(false), static_cast<int>(core.points.size()));
  EXPECT_TRUE(window_->profile_view()->summary_text().contains(
      QString::number(static_cast<qulonglong>(core.points_in_slice))))
      << window_->profile_view()->summary_text().toStdString();
  for (const ProfilePoint& p : qa()->profile_initial()->points) {
    ASSERT_LE(std::abs(p.across_m), 0.5 * section.width_m + 1e-4);
    ASSERT_GE(p.along_m, -1e-4);
    ASSERT_LE(p.along_m, section.LengthM() + 1e-4);
  }
  // The line-pair distances along it: one sample per (bin, pair) of the core's.
  ASSERT_FALSE(core.bins.empty());
  window_->profile_view()->ShowDistances(true);
  EXPECT_EQ(window_->profile_view()->drawn_points(false), static_cast<int>(core.bins.size()));
  window_->profile_view()->ShowDistances(false);
  EXPECT_EQ(window_->profile_view()->drawn_points(false), static_cast<int>(core.points.size()));
  // Brute force over the clouds: the same count.
  std::size_t inside = 0;
  std::vector<Eigen::Vector3d> points;
  for (const LineCloud& cloud : clouds()) {
    GeoreferenceLine(cloud, model()->extrinsics().ToBodyFromLidar(), &points);
    for (const Eigen::Vector3d& p : points) inside += InSlice(section, p.head<2>()) ? 1 : 0;
  }
  EXPECT_EQ(inside, core.points_in_slice);
}

// Two clicks in the 3D view set the section's ends to the picked points (local frame).
TEST_F(StripQaTest, TwoClicksInTheViewSetTheSection) {
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  CloudView* view = window_->cloud_view();
  view->ResetCamera();
  view->vtk_widget()->RenderNow();
  const DisplayCloud& cloud = view->cloud();
  ASSERT_GT(cloud.points_m.size(), 1000u);
  auto click_at = [&](std::size_t index) {
    auto coordinate = vtkSmartPointer<vtkCoordinate>::New();
    coordinate->SetCoordinateSystemToWorld();
    const Eigen::Vector3f& p = cloud.points_m[index];
    coordinate->SetValue(p.x(), p.y(), p.z());
    const int* display = coordinate->GetComputedDisplayValue(view->vtk_widget()->renderer());
    const double ratio = view->vtk_widget()->devicePixelRatioF();
    const QPoint click(static_cast<int>(display[0] / ratio),
                       static_cast<int>(view->vtk_widget()->height() - 1 - display[1] / ratio));
    QTest::mouseClick(view->vtk_widget(), Qt::LeftButton, {}, click);
    Pump(50);
  };
  const int selected_before = model()->selected_line();
  std::vector<int> picked;  // the displayed points the view reports as clicked
  QObject guard;
  QObject::connect(view, &CloudView::pointPicked, &guard,
                   [&](int index, Qt::KeyboardModifiers) { picked.push_back(index); });
  window_->profile_view()->StartPicking();
  ASSERT_TRUE(window_->profile_view()->picking());
  click_at(cloud.points_m.size() / 3);
  EXPECT_TRUE(window_->profile_view()->picking());  // waiting for B
  click_at(2 * cloud.points_m.size() / 3);
  EXPECT_FALSE(window_->profile_view()->picking());
  ASSERT_EQ(picked.size(), 2u) << "a click picked nothing";
  // The section runs between the picked points (display position + origin, local frame).
  auto plan_of = [&](int index) {
    return (cloud.points_m[index].cast<double>() + model()->display_origin()).head<2>().eval();
  };
  EXPECT_LT((qa()->section().a_m - plan_of(picked[0])).norm(), 1e-6);
  EXPECT_LT((qa()->section().b_m - plan_of(picked[1])).norm(), 1e-6);
  EXPECT_EQ(model()->selected_line(), selected_before);  // the clicks selected nothing
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  EXPECT_GT(qa()->profile_initial()->points_in_slice, 0u);
}

// The map tab shows the core's cells before and after calibration and both RMS values.
TEST_F(StripQaTest, DifferenceMapTabShowsTheCoresCellsAndRms) {
  ASSERT_TRUE(EnsureCalibration());
  DifferenceMapView* view = window_->difference_map_view();
  window_->tabs()->setCurrentWidget(view);

  // After: the calibrated extrinsics on the clouds posed at the calibrated time offset.
  std::vector<LineCloud> calibrated_clouds = clouds();
  const double correction_s = model()->result()->lidar_time_offset_s -
                              model()->flight()->prepared->manifest.lidar_time_offset_s;
  for (LineCloud& cloud : calibrated_clouds) RePoseLineCloud(&cloud, correction_s);
  const StripDifferenceMap after = ComputeStripDifferenceMap(
      calibrated_clouds, model()->result()->estimate.ToBodyFromLidar(), qa()->map_options());
  // Before: on the calibrated map's cells (the same ground).
  const StripDifferenceMap before = ComputeStripDifferenceMap(
      clouds(), model()->extrinsics().ToBodyFromLidar(), qa()->map_options(), nullptr, &after);
  const StripDifferenceMap before_alone = ComputeStripDifferenceMap(
      clouds(), model()->extrinsics().ToBodyFromLidar(), qa()->map_options());
  std::printf("  before on its own planar cells: RMS %.2f cm over %zu cells\n",
              before_alone.rms_m * 100, before_alone.cells.size());
  for (const StripDifferenceMap* m : {&before_alone, &after}) {
    std::printf(
        "  fits: %zu accepted, %zu too few points, %zu not spread, %zu too steep, %zu "
        "not planar; %zu line pairs\n",
        m->fits.accepted, m->fits.too_few_points, m->fits.not_spread, m->fits.too_steep,
        m->fits.not_planar, m->pairs.size());
  }
  ASSERT_GT(before.cells.size(), 100u);
  ASSERT_GT(after.cells.size(), 100u);
  std::printf(
      "demo difference map (%.2f m cells): before RMS %.2f cm over %zu cells, after "
      "RMS %.2f cm over %zu cells (%.2f s for both)\n",
      before.cell_size_m, before.rms_m * 100, before.cells.size(), after.rms_m * 100,
      after.cells.size(), qa()->last_map_seconds());
  view->ShowCalibrated(false);
  EXPECT_EQ(view->shown_cell_count(), before.cells.size());
  view->ShowCalibrated(true);
  ASSERT_TRUE(view->showing_calibrated());
  EXPECT_EQ(view->shown_cell_count(), after.cells.size());
  EXPECT_NEAR(view->map(false)->rms_m, before.rms_m, 1e-9);
  EXPECT_NEAR(view->map(true)->rms_m, after.rms_m, 1e-9);
  const QString summary = view->summary_text();
  EXPECT_TRUE(summary.contains(QString::number(before.rms_m * 100, 'f', 2) + " cm"))
      << summary.toStdString();
  EXPECT_TRUE(summary.contains(QString::number(after.rms_m * 100, 'f', 2) + " cm"))
      << summary.toStdString();
  // The calibration brings the lines together.
  EXPECT_LT(after.rms_m, before.rms_m);
  // The picture is drawn: coloured cells, not a blank.
  const QImage image = view->MapImage(true);
  ASSERT_FALSE(image.isNull());
  EXPECT_GT(testing::DistinctColors(image), 20);

  // A coarser cell size is recomputed in the worker and shown.
  view->SetCellSize(2.0);
  StripDifferenceOptions coarse = qa()->map_options();
  coarse.cell_size_m = 2.0;
  ASSERT_TRUE(qa()->SetMapOptions(coarse));
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  EXPECT_EQ(view->map(false)->cell_size_m, 2.0);
  const StripDifferenceMap coarse_after = ComputeStripDifferenceMap(
      calibrated_clouds, model()->result()->estimate.ToBodyFromLidar(), coarse);
  EXPECT_EQ(view->map(true)->cells.size(), coarse_after.cells.size());
  EXPECT_EQ(view->map(false)->cells.size(),
            ComputeStripDifferenceMap(clouds(), model()->extrinsics().ToBodyFromLidar(), coarse,
                                      nullptr, &coarse_after)
                .cells.size());
  ASSERT_TRUE(qa()->SetMapOptions(StripDifferenceOptions()));
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
}

// The HTML report holds both maps with their RMS, the histogram and the profile.
TEST_F(StripQaTest, ReportHoldsTheMapsHistogramAndProfile) {
  ASSERT_TRUE(EnsureCalibration());
  ASSERT_TRUE(qa()->SetSection(qa()->DefaultSection()));
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  const QString path = QDir::current().filePath("strip_qa_report.html");
  window_->WriteReport(path);
  QFile file(path);
  ASSERT_TRUE(file.open(QIODevice::ReadOnly));
  const QString html = QString::fromUtf8(file.readAll());
  const StripDifferenceMap* before = window_->difference_map_view()->map(false);
  const StripDifferenceMap* after = window_->difference_map_view()->map(true);
  ASSERT_NE(before, nullptr);
  ASSERT_NE(after, nullptr);
  for (const QString& expected :
       {QStringLiteral("Strip-difference map, initial extrinsics: RMS %1 cm")
            .arg(before->rms_m * 100, 0, 'f', 2),
        QStringLiteral("Strip-difference map, calibrated extrinsics: RMS %1 cm")
            .arg(after->rms_m * 100, 0, 'f', 2),
        QStringLiteral("Histogram of the strip differences"), QStringLiteral("<h2>Profile: "),
        QStringLiteral("Line-pair distances along the profile")}) {
    EXPECT_TRUE(html.contains(expected)) << expected.toStdString();
  }
  // 5 of the calibration, 2 maps, the histogram, the profile's points and distances.
  EXPECT_GE(html.count("<img"), 10);
}

// The section is saved with the session and comes back when it is reopened; files without it
// open with the default section, a broken one is refused with the key named.
TEST_F(StripQaTest, SessionKeepsTheProfileSection) {
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  ProfileSection saved = qa()->DefaultSection();
  saved.a_m += Eigen::Vector2d(1.25, -0.5);
  saved.width_m = 4.5;
  ASSERT_TRUE(qa()->SetSection(saved));
  const QString path = QDir::current().filePath("profile.bsession.json");
  model()->SaveSession(path);
  ProfileSection other = saved;
  other.width_m = 1.0;
  ASSERT_TRUE(qa()->SetSection(other));
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 60000));
  model()->OpenSession(path);
  ASSERT_TRUE(WaitUntil([&] { return Idle(model()); }, 120000));
  EXPECT_TRUE(qa()->section() == saved);
  const ProfileSection shown = window_->profile_view()->section();
  EXPECT_NEAR(shown.a_m.x(), saved.a_m.x(), 0.005);
  EXPECT_NEAR(shown.width_m, 4.5, 1e-9);

  SessionFile session = ReadSessionFile(path);
  ASSERT_TRUE(session.profile.has_value());
  session.profile.reset();
  const SessionFile without = SessionFromJson(SessionToJson(session), "old.bsession.json");
  EXPECT_FALSE(without.profile.has_value());
  std::string text = SessionToJson(ReadSessionFile(path));
  const std::size_t at = text.find("\"width_m\": 4.5");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 14, "\"width_m\": -1");
  try {
    SessionFromJson(text, "bad.bsession.json");
    ADD_FAILURE() << "a negative width was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("profile"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace boresight::ui
