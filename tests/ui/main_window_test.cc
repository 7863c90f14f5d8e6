// The main window opens under Xvfb with the embedded VTK view and the chart side by side,
// and VTK really renders into its native child window.

#include "ui/main_window.h"

#include <gtest/gtest.h>

#include <QApplication>

#include "tests/ui/gui_test_support.h"
#include "ui/charts/heading_chart.h"
#include "ui/view3d/cloud_view.h"
#include "ui/view3d/vtk_view_widget.h"

namespace boresight::ui {
namespace {

using testing::EnsureApplication;
using testing::GreyStdDev;
using testing::WaitUntil;

TEST(MainWindowTest, VtkViewRendersNonBlankPixelsBesideTheChart) {
  EnsureApplication();
  MainWindow window;
  window.show();
  VtkViewWidget* vtk = window.cloud_view()->vtk_widget();
  ASSERT_TRUE(WaitUntil([&] { return vtk->render_count() > 0; }, 10000))
      << "the VTK view never rendered";
  const QImage image = vtk->GrabFramebuffer();
  ASSERT_FALSE(image.isNull());
  image.save("main_window_vtk_view.png");
  EXPECT_GE(image.width(), 100);
  EXPECT_GE(image.height(), 100);
  // A gradient background plus the axes marker: far from uniform.
  EXPECT_GT(GreyStdDev(image), 3.0);

  // The chart sits to the right of the 3D view, both visible.
  HeadingChart* chart = window.heading_chart();
  ASSERT_TRUE(chart->isVisible());
  const QPoint vtk_left = vtk->mapTo(&window, QPoint(0, 0));
  const QPoint chart_left = chart->mapTo(&window, QPoint(0, 0));
  EXPECT_GT(chart_left.x(), vtk_left.x() + vtk->width() / 2);
  const QImage chart_image = chart->grab().toImage();
  EXPECT_GT(GreyStdDev(chart_image), 3.0);
}

}  // namespace
}  // namespace boresight::ui
