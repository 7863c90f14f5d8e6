// The main window without a flight: its layout (geometry, splitter, tab) comes back from
// QSettings, and a flight that fails to open leaves the defaults in the panel and says what
// happened in the status bar.

#include <gtest/gtest.h>

#include <QDir>
#include <QFile>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QSplitter>
#include <QTabWidget>

#include "tests/ui/gui_test_support.h"
#include "ui/main_window.h"
#include "ui/model/flight_session_model.h"
#include "ui/panels/slider_spin.h"
#include "ui/panels/tuning_panel.h"

namespace boresight::ui {
namespace {

using testing::EnsureApplication;
using testing::Pump;
using testing::WaitUntil;

class WindowStateTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Settings in the working folder, never the user's.
    qputenv("XDG_CONFIG_HOME", QDir::current().filePath("config").toUtf8());
    EnsureApplication();
  }
  void SetUp() override { QSettings().remove("window"); }
  void TearDown() override { QSettings().remove("window"); }
};

TEST_F(WindowStateTest, GeometrySplitterAndTabAreRestored) {
  QSize size;
  QList<int> splitter_sizes;
  {
    MainWindow window;
    window.SetShowMessageBoxes(false);
    window.show();
    window.resize(1150, 760);
    window.splitter()->setSizes({250, 450});
    window.tabs()->setCurrentIndex(2);
    ASSERT_TRUE(WaitUntil([&] { return window.size() == QSize(1150, 760); }, 5000))
        << window.width() << "x" << window.height() << ", minimum "
        << window.minimumSizeHint().width() << "x" << window.minimumSizeHint().height();
    Pump(50);
    size = window.size();
    splitter_sizes = window.splitter()->sizes();
    ASSERT_NE(splitter_sizes.front(), splitter_sizes.back());  // not the default halves
    window.close();
  }
  MainWindow reopened;
  reopened.SetShowMessageBoxes(false);
  reopened.show();
  Pump(100);
  EXPECT_EQ(reopened.size(), size);
  EXPECT_EQ(reopened.tabs()->currentIndex(), 2);
  const QList<int> restored = reopened.splitter()->sizes();
  ASSERT_EQ(restored.size(), splitter_sizes.size());
  for (int i = 0; i < restored.size(); ++i) EXPECT_NEAR(restored[i], splitter_sizes[i], 2) << i;

  // Without saved settings: the default size (inside the screen) and the first tab.
  QSettings().remove("window");
  MainWindow fresh;
  EXPECT_EQ(fresh.tabs()->currentIndex(), 0);
  EXPECT_NE(fresh.size(), size);
  EXPECT_LE(fresh.width(), fresh.screen()->availableSize().width());
}

// A manifest whose trajectory and LiDAR files exist but hold no valid data.
QString WriteBrokenFlight() {
  const QString folder = QDir::current().filePath("broken_flight");
  QDir().mkpath(folder);
  for (const char* name : {"lidar.pcap", "trajectory.out"}) {
    QFile f(QDir(folder).filePath(name));
    EXPECT_TRUE(f.open(QIODevice::WriteOnly));
    f.write("not a recording\n");
  }
  const QString manifest = QDir(folder).filePath("flight.yaml");
  QFile f(manifest);
  EXPECT_TRUE(f.open(QIODevice::WriteOnly));
  f.write(
      "boresight_flight: 1\n"
      "name: broken\n"
      "lidar: {path: lidar.pcap, format: velodyne-pcap}\n"
      "trajectory: {path: trajectory.out, format: sbet}\n"
      "initial_body_from_lidar: {roll_deg: 90, pitch_deg: 0, yaw_deg: 90, x_m: 0.1, y_m: 0, "
      "z_m: 0.2}\n");
  return manifest;
}

TEST_F(WindowStateTest, FailedOpenLeavesDefaultsAndSaysWhatHappened) {
  MainWindow window;
  window.SetShowMessageBoxes(false);
  window.show();
  TuningPanel* panel = window.tuning_panel();
  const PipelineOptions defaults;
  auto expect_defaults = [&](const char* when) {
    PipelineOptions shown;
    shown.planes.max_iterations = -1;  // so that a field the panel does not write shows up
    panel->ApplyTo(&shown);
    EXPECT_NEAR(shown.planes.distance_threshold_m, defaults.planes.distance_threshold_m, 1e-9)
        << when;
    EXPECT_EQ(shown.planes.max_iterations, defaults.planes.max_iterations) << when;
    EXPECT_EQ(shown.planes.min_points, defaults.planes.min_points) << when;
    EXPECT_NEAR(shown.planes.voxel_size_m, defaults.planes.voxel_size_m, 1e-9) << when;
    EXPECT_EQ(shown.beam_groups, defaults.beam_groups) << when;
    EXPECT_NEAR(shown.association.max_normal_angle_deg, defaults.association.max_normal_angle_deg,
                1e-9)
        << when;
    EXPECT_NEAR(shown.association.max_distance_m, defaults.association.max_distance_m, 1e-9)
        << when;
    EXPECT_NEAR(shown.association.extent_margin_m, defaults.association.extent_margin_m, 1e-9)
        << when;
    EXPECT_EQ(shown.planes.method, defaults.planes.method) << when;
  };
  expect_defaults("before opening anything");
  EXPECT_TRUE(window.status_text().contains("No flight open"))
      << window.status_text().toStdString();
  EXPECT_FALSE(panel->detect_button()->isEnabled());

  window.OpenPath(WriteBrokenFlight());
  ASSERT_TRUE(WaitUntil([&] { return !window.model()->busy(); }, 30000));
  Pump(50);
  ASSERT_FALSE(window.model()->has_flight());
  expect_defaults("after the failed open");
  const QString status = window.status_text();
  EXPECT_TRUE(status.contains("failed")) << status.toStdString();
  EXPECT_TRUE(status.contains("flight.yaml")) << status.toStdString();
  EXPECT_FALSE(status.contains("reading")) << status.toStdString();
  EXPECT_FALSE(panel->detect_button()->isEnabled());
  EXPECT_FALSE(panel->extrinsic_slider(0)->isEnabled());

  // A manifest that does not exist: said in the status bar too.
  window.OpenPath(QDir::current().filePath("no_such_flight.yaml"));
  EXPECT_TRUE(window.status_text().contains("no_such_flight.yaml"))
      << window.status_text().toStdString();
  expect_defaults("after a missing manifest");
}

// Each option the tuning panel edits takes its tooltip from the core's table; the panel's own
// explanation of a widget stays after it.
TEST_F(WindowStateTest, TuningTooltipsAreTheOptionDescriptions) {
  TuningPanel panel;
  const char* keys[] = {"planes.method",
                        "planes.distance_threshold_m",
                        "planes.max_iterations",
                        "planes.min_points",
                        "planes.voxel_size_m",
                        "beam_groups",
                        "association.max_normal_angle_deg",
                        "association.max_distance_m",
                        "association.extent_margin_m"};
  for (const char* key : keys) {
    QWidget* widget = panel.option_widget(key);
    ASSERT_NE(widget, nullptr) << key;
    const PipelineOptionDoc doc = PipelineOptionDocOf(key);
    const QString tip = widget->toolTip();
    EXPECT_TRUE(tip.contains(QString::fromStdString(doc.description).toHtmlEscaped()))
        << key << ": " << tip.toStdString();
    EXPECT_TRUE(tip.contains(QString::fromStdString(doc.key))) << key;
    EXPECT_TRUE(tip.contains("default " + QString::fromStdString(doc.default_value))) << key;
  }
  EXPECT_EQ(panel.option_widget("solver.loss"), nullptr);
  EXPECT_EQ(panel.option_widget("distance_threshold_m"), nullptr);
  EXPECT_EQ(panel.option_widget("planes.distance_threshold_m"), panel.distance_threshold_slider());
  const QString beams = panel.option_widget("beam_groups")->toolTip();
  EXPECT_GT(beams.indexOf("1 = whole lines."), beams.indexOf("backward-looking beams"))
      << beams.toStdString();
}

}  // namespace
}  // namespace boresight::ui
