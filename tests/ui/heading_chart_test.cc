// The heading chart draws headings wrap-free: a line flown at 180° (samples jittering between
// +179.x and -179.x) is one flat stroke, not a zebra between the chart's top and bottom.

#include "ui/charts/heading_chart.h"

#include <gtest/gtest.h>

#include <QChart>
#include <cmath>

#include "tests/ui/gui_test_support.h"

namespace boresight::ui {
namespace {

using testing::EnsureApplication;
using testing::Pump;

// 10 Hz: a line north (0°) for 40 s, a 20 s turn through east, a line south (±180°, jittering
// across the seam every sample) for 40 s.
HeadingChartData NorthTurnSouth() {
  HeadingChartData data;
  for (int i = 0; i < 1000; ++i) {
    const double t = 0.1 * i;
    double heading = 0.0;
    if (t < 40.0) {
      heading = (i % 2 == 0 ? 0.4 : -0.4);
    } else if (t < 60.0) {
      heading = 180.0 * (t - 40.0) / 20.0;
    } else {
      heading = (i % 2 == 0 ? 179.6 : -179.6);
    }
    data.time_s.push_back(t);
    data.heading_deg.push_back(heading);
    data.height_m.push_back(100.0 + 0.01 * i);
  }
  data.lines = {{0, 0.0, 40.0}, {1, 60.0, 99.9}};
  return data;
}

TEST(WrapFreeHeadingsTest, MovesTheSeamToTheLeastVisitedHeading) {
  const HeadingChartData data = NorthTurnSouth();
  double seam = 0.0;
  const std::vector<double> drawn = WrapFreeHeadings(data.heading_deg, &seam);
  ASSERT_EQ(drawn.size(), data.heading_deg.size());
  // The flight never heads west: the seam lies there, at -90° (so east reads 90°).
  EXPECT_NEAR(seam, -90.0, 30.0);
  for (std::size_t i = 0; i < drawn.size(); ++i) {
    // The same direction, only another multiple of 360°.
    EXPECT_NEAR(std::remainder(drawn[i] - data.heading_deg[i], 360.0), 0.0, 1e-9) << i;
    if (i > 0) {
      EXPECT_LT(std::abs(drawn[i] - drawn[i - 1]), 20.0) << "jump at sample " << i;
    }
  }
  // The south line sits around +180, both of its jittering halves.
  EXPECT_NEAR(drawn.back(), 180.4, 1e-9);
  EXPECT_NEAR(drawn[drawn.size() - 2], 179.6, 1e-9);
  // Headings that visit every direction equally keep the data's own wrap.
  std::vector<double> circle;
  for (int i = 0; i < 360; ++i) circle.push_back(std::remainder(i + 0.5, 360.0));
  EXPECT_EQ(WrapFreeHeadings(circle, &seam).size(), circle.size());
  EXPECT_NEAR(seam, -180.0, 1e-9);
  // A flight that never heads north (lines east and west, turns through south): the seam is
  // north and the headings read 0..360.
  std::vector<double> east_west;
  for (int i = 0; i <= 180; ++i) east_west.push_back(std::remainder(90.0 + i, 360.0));
  const std::vector<double> drawn_ew = WrapFreeHeadings(east_west, &seam);
  EXPECT_NEAR(seam, 0.0, 30.0);
  EXPECT_NEAR(drawn_ew.front(), 90.0, 1e-9);
  EXPECT_NEAR(drawn_ew.back(), 270.0, 1e-9);
}

TEST(HeadingChartTest, LineAt180DegreesIsOneFlatStroke) {
  EnsureApplication();
  HeadingChart chart;
  chart.resize(420, 320);  // narrow, as beside the 3D view
  chart.show();
  chart.SetData(NorthTurnSouth());
  Pump(100);
  chart.grab().save("heading_chart_north_south.png");  // for a look (CI artifacts)

  const std::vector<QList<QPointF>> segments = chart.heading_segments();
  ASSERT_EQ(segments.size(), 1u) << "the heading was cut into pieces";
  const QList<QPointF>& points = segments.front();
  EXPECT_EQ(chart.series_point_count(), static_cast<int>(points.size()));
  ASSERT_GT(points.size(), 500);
  double south_min = 1e9, south_max = -1e9;
  for (int i = 1; i < points.size(); ++i) {
    EXPECT_LT(std::abs(points[i].y() - points[i - 1].y()), 20.0)
        << "a stroke of " << points[i].y() - points[i - 1].y() << " deg at t=" << points[i].x();
    if (points[i].x() >= 60.0) {
      south_min = std::min(south_min, points[i].y());
      south_max = std::max(south_max, points[i].y());
    }
  }
  EXPECT_LT(south_max - south_min, 1.0);  // flat: 179.6 .. 180.4
  // Every sample inside the axis, which spans the flight's headings.
  for (const QPointF& p : points) {
    EXPECT_GE(p.y(), chart.heading_axis_min());
    EXPECT_LE(p.y(), chart.heading_axis_max());
  }
  EXPECT_LE(chart.heading_axis_max() - chart.heading_axis_min(), 360.0);

  // The legend stays short (the lines are named on their bands) and the bands are labelled.
  EXPECT_EQ(chart.legend_labels(), (QStringList{"turns", "heading", "height"}));
  EXPECT_EQ(chart.band_labels(), (QStringList{"line 0", "line 1"}));
}

}  // namespace
}  // namespace boresight::ui
