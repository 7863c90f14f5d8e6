// The difference-map tab on a hand-computed map (two lines, known offset and tilt): it shows
// exactly the map's cells, their RMS, and colours them by sign.

#include "ui/charts/difference_map_view.h"

#include <gtest/gtest.h>

#include <QChartView>
#include <QLineSeries>
#include <cmath>

#include "core/qa/strip_difference.h"
#include "tests/core/qa/qa_test_clouds.h"
#include "tests/ui/gui_test_support.h"

namespace boresight::ui {
namespace {

// Line 0 flat at 0 over [0, 4) x [0, 2), line 1 the plane 0.10 + 0.05 east over [2, 6) x
// [0, 2): four overlapping 1 m cells, 0.225 m (ix 2) and 0.275 m (ix 3) apart.
std::vector<LineCloud> HandClouds() {
  std::vector<Eigen::Vector3d> line0, line1;
  for (int i = 0; i < 60; ++i) {
    for (int j = 0; j < 20; ++j) {
      const double x = 0.05 + 0.1 * i, y = 0.05 + 0.1 * j;
      if (x < 4) line0.emplace_back(x, y, 0.0);
      if (x > 2) line1.emplace_back(x, y, 0.10 + 0.05 * x);
    }
  }
  return {::boresight::testing::MakeCloud(0, line0), ::boresight::testing::MakeCloud(1, line1)};
}

TEST(DifferenceMapViewTest, ShowsTheHandComputedCellsAndRms) {
  testing::EnsureApplication();
  const std::vector<LineCloud> clouds = HandClouds();
  auto before = std::make_shared<const StripDifferenceMap>(
      ComputeStripDifferenceMap(clouds, Rigid3d::Identity(), StripDifferenceOptions()));
  ASSERT_EQ(before->cells.size(), 4u);
  DifferenceMapView view;
  view.resize(600, 700);
  view.show();
  view.SetMaps(before, nullptr);
  EXPECT_FALSE(view.showing_calibrated());
  view.ShowCalibrated(true);  // no calibration: stays on the initial map
  EXPECT_FALSE(view.showing_calibrated());
  EXPECT_EQ(view.shown_cell_count(), 4u);
  const double rms_cm = 100 * std::sqrt((2 * 0.225 * 0.225 + 2 * 0.275 * 0.275) / 4);  // 25.12
  EXPECT_TRUE(view.summary_text().contains(QString("RMS %1 cm").arg(rms_cm, 0, 'f', 2)))
      << view.summary_text().toStdString();
  EXPECT_TRUE(view.summary_text().contains("over 4 cells"));

  // All four cells are positive (line 1 above line 0): red, no blue.
  auto count_colours = [](const QImage& image, int* red, int* blue) {
    *red = *blue = 0;
    for (int y = 0; y < image.height(); ++y) {
      for (int x = 0; x < image.width(); ++x) {
        const QColor c = image.pixelColor(x, y);
        if (c.red() > c.blue() + 40 && c.green() < c.red() - 40) ++*red;
        if (c.blue() > c.red() + 40 && c.green() < c.blue() - 20) ++*blue;
      }
    }
  };
  // The colour bar holds both (an empty map's picture has the bar only); the cells are the rest.
  const StripDifferenceMap empty =
      ComputeStripDifferenceMap({clouds[0]}, Rigid3d::Identity(), StripDifferenceOptions());
  ASSERT_TRUE(empty.empty());
  int bar_red = 0, bar_blue = 0, red = 0, blue = 0;
  count_colours(RenderDifferenceMap(empty, -1, -1, 0.5, "empty"), &bar_red, &bar_blue);
  count_colours(view.MapImage(false), &red, &blue);
  EXPECT_GT(red, bar_red + 1000);  // four cells of at least 160 x 160 px
  EXPECT_LE(blue, bar_blue + 10);

  // With the calibrated map (here: line 1 moved 0.5 m down), the toggle shows it.
  std::vector<LineCloud> lowered = clouds;
  for (PosedPoint& p : lowered[1].points) p.point_in_lidar_m.z() -= 0.5f;
  auto calibrated = std::make_shared<const StripDifferenceMap>(
      ComputeStripDifferenceMap(lowered, Rigid3d::Identity(), StripDifferenceOptions()));
  view.SetMaps(before, calibrated);
  view.ShowCalibrated(true);
  ASSERT_TRUE(view.showing_calibrated());
  EXPECT_EQ(view.shown_cell_count(), 4u);
  count_colours(view.MapImage(true), &red, &blue);
  EXPECT_GT(blue, bar_blue + 1000);
  EXPECT_LE(red, bar_red + 10);
  // The histogram counts the four cells of each map.
  for (QAbstractSeries* s : view.histogram_view()->chart()->series()) {
    double cells = 0;
    const QList<QPointF> points = static_cast<QLineSeries*>(s)->points();
    for (int i = 1; i < points.size(); i += 4) cells += points[i].y();
    EXPECT_EQ(cells, 4.0) << s->name().toStdString();
  }
}

}  // namespace
}  // namespace boresight::ui
