// The 3D view draws its cloud with depth among VTK's actors: a trajectory above a patch of
// points shows over it, one below is hidden by it; and a click picks the point under it.

#include "ui/view3d/cloud_view.h"

#include <gtest/gtest.h>
#include <vtkCamera.h>
#include <vtkCoordinate.h>
#include <vtkRenderer.h>

#include <QColor>
#include <QImage>
#include <QSignalSpy>
#include <QTest>
#include <cstdlib>

#include "tests/ui/gui_test_support.h"
#include "ui/view3d/vtk_view_widget.h"

namespace boresight::ui {
namespace {

using testing::EnsureApplication;
using testing::WaitUntil;

// A 20 m x 20 m patch of points at z = 0, 5 cm apart, all of flight line 0.
DisplayCloud Patch() {
  DisplayCloud cloud;
  for (int i = 0; i <= 400; ++i) {
    for (int j = 0; j <= 400; ++j) {
      cloud.points_m.emplace_back(-10.0f + 0.05f * i, -10.0f + 0.05f * j, 0.0f);
    }
  }
  const std::size_t n = cloud.points_m.size();
  cloud.line_id.assign(n, 0);
  cloud.plane_id.assign(n, -1);
  cloud.group_id.assign(n, -1);
  cloud.intensity.assign(n, 100);
  cloud.total_points = n;
  return cloud;
}

// A straight trajectory of flight line 1 from (-5, 2, z) to (5, 2, z).
DisplayTrajectory TrajectoryAt(float z) {
  DisplayTrajectory t;
  for (int k = 0; k <= 10; ++k) {
    t.positions_m.emplace_back(-5.0f + k, 2.0f, z);
    t.line_id.push_back(1);
  }
  return t;
}

QColor Category(int id) {
  unsigned char rgb[3];
  CategoryColor(id, rgb);
  return QColor(rgb[0], rgb[1], rgb[2]);
}

bool Near(const QColor& a, const QColor& b) {
  return std::abs(a.red() - b.red()) <= 3 && std::abs(a.green() - b.green()) <= 3 &&
         std::abs(a.blue() - b.blue()) <= 3;
}

class CloudViewTest : public ::testing::Test {
 protected:
  void SetUp() override {
    EnsureApplication();
    view_ = std::make_unique<CloudView>();
    view_->resize(400, 300);
    view_->show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(view_.get()));
    view_->SetCloud(Patch(), false);
    // Straight down from 40 m, north up.
    vtkCamera* camera = view_->vtk_widget()->renderer()->GetActiveCamera();
    camera->SetFocalPoint(0, 0, 0);
    camera->SetPosition(0, 0, 40);
    camera->SetViewUp(0, 1, 0);
    view_->vtk_widget()->renderer()->ResetCameraClippingRange();
  }
  // The colour drawn where world point (x, y, z) projects, and its window position (Qt's, y
  // down).
  QColor ColorAt(double x, double y, double z, QPoint* at = nullptr) {
    view_->vtk_widget()->renderer()->ResetCameraClippingRange();  // the props as they are now
    const QImage image = view_->vtk_widget()->GrabFramebuffer();
    auto coordinate = vtkSmartPointer<vtkCoordinate>::New();
    coordinate->SetCoordinateSystemToWorld();
    coordinate->SetValue(x, y, z);
    const int* display = coordinate->GetComputedDisplayValue(view_->vtk_widget()->renderer());
    const QPoint pixel(display[0], image.height() - 1 - display[1]);
    if (at != nullptr) *at = pixel;
    return image.pixelColor(pixel);
  }
  std::unique_ptr<CloudView> view_;
};

TEST_F(CloudViewTest, ATrajectoryAboveThePointsShowsAndOneBelowIsHidden) {
  const QColor cloud = Category(0), line = Category(1);
  ASSERT_FALSE(Near(cloud, line));
  // Without a trajectory: the cloud's colour where the trajectory will be.
  EXPECT_TRUE(Near(ColorAt(0, 2, 0), cloud)) << ColorAt(0, 2, 0).name().toStdString();
  view_->SetTrajectory(TrajectoryAt(5.0f));
  EXPECT_TRUE(Near(ColorAt(0, 2, 5), line)) << ColorAt(0, 2, 5).name().toStdString();
  view_->SetTrajectory(TrajectoryAt(-5.0f));
  EXPECT_TRUE(Near(ColorAt(0, 2, -5), cloud)) << ColorAt(0, 2, -5).name().toStdString();
  // Beside the patch the line below it shows.
  auto beside = TrajectoryAt(-5.0f);
  for (auto& p : beside.positions_m) p.x() += 20.0f;  // x 15..25: outside the patch
  view_->SetTrajectory(beside);
  vtkCamera* camera = view_->vtk_widget()->renderer()->GetActiveCamera();
  camera->SetPosition(8, 0, 60);
  camera->SetFocalPoint(8, 0, 0);
  view_->vtk_widget()->renderer()->ResetCameraClippingRange();
  EXPECT_TRUE(Near(ColorAt(20, 2, -5), line)) << ColorAt(20, 2, -5).name().toStdString();
}

TEST_F(CloudViewTest, AClickPicksThePointDrawnUnderIt) {
  QPoint at;
  ColorAt(3.0, -4.0, 0.0, &at);
  QSignalSpy picked(view_.get(), &CloudView::pointPicked);
  QTest::mouseClick(view_->vtk_widget(), Qt::LeftButton, {}, at);
  ASSERT_TRUE(WaitUntil([&] { return picked.count() > 0; }, 2000));
  const int index = picked.takeFirst().at(0).toInt();
  ASSERT_GE(index, 0);
  const Eigen::Vector3f& p = view_->cloud().points_m.at(static_cast<std::size_t>(index));
  // Within the picking radius (a few pixels, about 0.15 m per pixel here) of the click.
  EXPECT_NEAR(p.x(), 3.0f, 0.6f);
  EXPECT_NEAR(p.y(), -4.0f, 0.6f);
}

}  // namespace
}  // namespace boresight::ui
