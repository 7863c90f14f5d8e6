#include "ui/view3d/cloud_view.h"

#include <vtkActor.h>
#include <vtkAxesActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkOrientationMarkerWidget.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

#include <QLabel>
#include <QLocale>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "ui/view3d/splat_cloud_prop.h"
#include "ui/view3d/vtk_view_widget.h"

namespace boresight::ui {

const char* ToString(ColorMode mode) {
  switch (mode) {
    case ColorMode::kFlightLine:
      return "flight line";
    case ColorMode::kPlane:
      return "plane";
    case ColorMode::kGroup:
      return "association group";
    case ColorMode::kHeight:
      return "height";
    case ColorMode::kIntensity:
      return "intensity";
  }
  return "?";
}

void CategoryColor(int id, unsigned char rgb[3]) {
  // A qualitative palette (Tableau 10 with its grey replaced, plus two), readable on a dark
  // background and never grey, which is kept for "none".
  static const unsigned char kPalette[][3] = {{78, 121, 167},  {242, 142, 43},  {225, 87, 89},
                                              {118, 183, 178}, {89, 161, 79},   {237, 201, 72},
                                              {176, 122, 161}, {255, 157, 167}, {156, 117, 95},
                                              {255, 80, 200},  {31, 190, 220},  {210, 240, 90}};
  constexpr int kCount = sizeof(kPalette) / sizeof(kPalette[0]);
  if (id < 0) {
    rgb[0] = rgb[1] = rgb[2] = 110;
    return;
  }
  for (int c = 0; c < 3; ++c) rgb[c] = kPalette[id % kCount][c];
}

namespace {

// A blue -> cyan -> yellow -> red ramp for t in [0, 1].
void RampColor(double t, unsigned char rgb[3]) {
  t = std::clamp(t, 0.0, 1.0);
  static const double kStops[4][3] = {{40, 60, 200}, {40, 200, 220}, {240, 220, 60}, {220, 50, 40}};
  const double s = t * 3.0;
  const int i = std::min(2, static_cast<int>(s));
  const double f = s - i;
  for (int c = 0; c < 3; ++c) {
    rgb[c] = static_cast<unsigned char>(kStops[i][c] * (1 - f) + kStops[i + 1][c] * f);
  }
}

// `prop` draws `points_m` (which must outlive it or be given again).
void DrawPoints(const std::vector<Eigen::Vector3f>& points_m, SplatCloudProp* prop) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "x, y, z floats in a row");
  prop->SetPoints(points_m.empty() ? nullptr : points_m.front().data(), points_m.size());
}

}  // namespace

CloudView::CloudView(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(2);
  view_ = new VtkViewWidget(this);
  layout->addWidget(view_, 1);
  status_ = new QLabel(this);
  status_->setObjectName("cloudStatus");
  status_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);  // never widens the view
  layout->addWidget(status_);

  // The cloud, and the slider's preview in its place while it is shown: 2-pixel dots.
  cloud_prop_ = vtkSmartPointer<SplatCloudProp>::New();
  view_->renderer()->AddViewProp(cloud_prop_);
  preview_prop_ = vtkSmartPointer<SplatCloudProp>::New();
  preview_prop_->VisibilityOff();
  view_->renderer()->AddViewProp(preview_prop_);

  trajectory_data_ = vtkSmartPointer<vtkPolyData>::New();
  auto trajectory_mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  trajectory_mapper->SetInputData(trajectory_data_);
  trajectory_mapper->SetColorModeToDirectScalars();
  trajectory_mapper->SetScalarModeToUseCellData();
  trajectory_actor_ = vtkSmartPointer<vtkActor>::New();
  trajectory_actor_->SetMapper(trajectory_mapper);
  trajectory_actor_->GetProperty()->SetLineWidth(3.0);
  trajectory_actor_->GetProperty()->LightingOff();
  view_->renderer()->AddActor(trajectory_actor_);
  section_data_ = vtkSmartPointer<vtkPolyData>::New();
  auto section_mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  section_mapper->SetInputData(section_data_);
  section_actor_ = vtkSmartPointer<vtkActor>::New();
  section_actor_->SetMapper(section_mapper);
  section_actor_->GetProperty()->SetColor(0.9, 0.1, 0.1);
  section_actor_->GetProperty()->SetLineWidth(3.0);
  section_actor_->GetProperty()->LightingOff();
  section_actor_->PickableOff();
  view_->renderer()->AddActor(section_actor_);

  // The frame's axes (E, N, U) in the lower-left corner, turning with the camera.
  auto axes = vtkSmartPointer<vtkAxesActor>::New();
  axes->SetXAxisLabelText("E");
  axes->SetYAxisLabelText("N");
  axes->SetZAxisLabelText("U");
  orientation_marker_ = vtkSmartPointer<vtkOrientationMarkerWidget>::New();
  orientation_marker_->SetOrientationMarker(axes);
  orientation_marker_->SetViewport(0.0, 0.0, 0.16, 0.22);
  orientation_marker_initialized_ = false;
  connect(view_, &VtkViewWidget::rendered, this, [this] {
    // The marker needs the interactor, which exists once the native window is attached.
    if (orientation_marker_initialized_) return;
    orientation_marker_initialized_ = true;
    orientation_marker_->SetInteractor(view_->interactor());
    orientation_marker_->SetEnabled(1);
    orientation_marker_->InteractiveOff();
    view_->RequestRender();
  });
  view_->renderer()->ResetCamera();

  connect(view_, &VtkViewWidget::clicked, this, &CloudView::OnClicked);
  UpdateStatus();
}

CloudView::~CloudView() = default;

void CloudView::SetCloud(const DisplayCloud& cloud, bool reset_camera) {
  EndPreview();
  cloud_ = cloud;
  DrawPoints(cloud_.points_m, cloud_prop_);
  Recolor();
  if (reset_camera) ResetCamera();
  UpdateStatus();
  view_->RequestRender();
}

bool CloudView::UpdatePositions(const std::vector<Eigen::Vector3f>& points_m) {
  if (points_m.size() != cloud_.points_m.size()) return false;
  EndPreview();
  cloud_.points_m = points_m;
  DrawPoints(cloud_.points_m, cloud_prop_);
  if (color_mode_ == ColorMode::kHeight) Recolor();
  view_->RequestRender();
  return true;
}

void CloudView::ShowPreview(const std::vector<Eigen::Vector3f>& positions_m,
                            const std::vector<std::uint32_t>& display_index) {
  const std::size_t n = std::min(positions_m.size(), display_index.size());
  preview_points_m_.assign(positions_m.begin(), positions_m.begin() + n);
  std::vector<std::uint8_t>& rgb = preview_prop_->colors();
  rgb.resize(3 * n);
  const std::vector<std::uint8_t>& cloud_rgb = cloud_prop_->colors();
  const std::size_t cloud_n = cloud_rgb.size() / 3;
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      rgb[3 * i + c] = display_index[i] < cloud_n ? cloud_rgb[3 * display_index[i] + c] : 128;
    }
  }
  DrawPoints(preview_points_m_, preview_prop_);
  preview_prop_->ColorsModified();
  preview_display_index_.assign(display_index.begin(), display_index.begin() + n);
  preview_count_ = n;
  showing_preview_ = true;
  cloud_prop_->VisibilityOff();
  preview_prop_->VisibilityOn();
  view_->RequestRender();
}

void CloudView::EndPreview() {
  if (!showing_preview_) return;
  showing_preview_ = false;
  preview_prop_->VisibilityOff();
  cloud_prop_->VisibilityOn();
}

void CloudView::SetTrajectory(const DisplayTrajectory& trajectory) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  auto colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colors->SetNumberOfComponents(3);
  const std::size_t n = trajectory.positions_m.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = trajectory.positions_m[i];
    points->InsertNextPoint(p.x(), p.y(), p.z());
  }
  // One polyline per run of equal line id; runs share their end point so the path is closed.
  std::size_t start = 0;
  while (start + 1 < n) {
    std::size_t end = start + 1;
    while (end < n && trajectory.line_id[end] == trajectory.line_id[start]) ++end;
    const std::size_t last = std::min(end, n - 1);
    lines->InsertNextCell(static_cast<vtkIdType>(last - start + 1));
    for (std::size_t i = start; i <= last; ++i) lines->InsertCellPoint(static_cast<vtkIdType>(i));
    unsigned char rgb[3];
    CategoryColor(trajectory.line_id[start], rgb);
    colors->InsertNextTypedTuple(rgb);
    start = last;
    if (end >= n) break;
  }
  trajectory_data_->SetPoints(points);
  trajectory_data_->SetLines(lines);
  trajectory_data_->GetCellData()->SetScalars(colors);
  trajectory_data_->Modified();
  view_->RequestRender();
}

void CloudView::SetSectionOutline(const std::vector<Eigen::Vector2f>& corners_m) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  float top = 0.0f;
  for (const Eigen::Vector3f& p : cloud_.points_m) top = std::max(top, p.z());
  if (corners_m.size() >= 2) {
    for (const Eigen::Vector2f& c : corners_m) points->InsertNextPoint(c.x(), c.y(), top + 0.5f);
    lines->InsertNextCell(static_cast<vtkIdType>(corners_m.size() + 1));
    for (std::size_t i = 0; i <= corners_m.size(); ++i) {
      lines->InsertCellPoint(static_cast<vtkIdType>(i % corners_m.size()));
    }
  }
  section_data_->SetPoints(points);
  section_data_->SetLines(lines);
  section_data_->Modified();
  view_->RequestRender();
}

void CloudView::SetColorMode(ColorMode mode) {
  color_mode_ = mode;
  Recolor();
  UpdateStatus();
  view_->RequestRender();
}

void CloudView::SetSelectedLine(int line_id) {
  if (selected_line_ == line_id) return;
  selected_line_ = line_id;
  Recolor();
  view_->RequestRender();
}

void CloudView::SetSelectedPlane(int plane_id) {
  if (selected_plane_ == plane_id) return;
  selected_plane_ = plane_id;
  Recolor();
  view_->RequestRender();
}

void CloudView::ResetCamera() {
  vtkRenderer* renderer = view_->renderer();
  if (!cloud_.points_m.empty()) {
    double bounds[6];
    const double* cloud_bounds = cloud_prop_->GetBounds();
    std::copy(cloud_bounds, cloud_bounds + 6, bounds);
    // An oblique view from the south-west, above.
    vtkCamera* camera = renderer->GetActiveCamera();
    const double cx = 0.5 * (bounds[0] + bounds[1]);
    const double cy = 0.5 * (bounds[2] + bounds[3]);
    const double cz = 0.5 * (bounds[4] + bounds[5]);
    camera->SetFocalPoint(cx, cy, cz);
    camera->SetPosition(cx - 1.0, cy - 1.5, cz + 1.2);
    camera->SetViewUp(0, 0, 1);
    renderer->ResetCamera(bounds);
    camera->Zoom(1.3);  // ResetCamera leaves a generous margin around the bounding sphere
  } else {
    renderer->ResetCamera();
  }
  view_->RequestRender();
}

void CloudView::Recolor() {
  const std::size_t n = cloud_.points_m.size();
  std::vector<std::uint8_t>& colors = cloud_prop_->colors();
  colors.resize(3 * n);
  float z_min = 0.0f, z_max = 1.0f;
  if (color_mode_ == ColorMode::kHeight && n > 0) {
    // Robust range: 2nd and 98th percentiles of a sample.
    std::vector<float> sample;
    const std::size_t step = std::max<std::size_t>(1, n / 5000);
    for (std::size_t i = 0; i < n; i += step) sample.push_back(cloud_.points_m[i].z());
    std::sort(sample.begin(), sample.end());
    z_min = sample[sample.size() * 2 / 100];
    z_max = sample[std::min(sample.size() - 1, sample.size() * 98 / 100)];
    if (z_max <= z_min) z_max = z_min + 1.0f;
  }
  std::uint8_t* out = colors.data();
  for (std::size_t i = 0; i < n; ++i) {
    unsigned char rgb[3] = {128, 128, 128};
    switch (color_mode_) {
      case ColorMode::kFlightLine:
        CategoryColor(cloud_.line_id[i], rgb);
        break;
      case ColorMode::kPlane:
        CategoryColor(cloud_.plane_id[i] < 0 ? -1 : cloud_.line_id[i], rgb);
        if (cloud_.plane_id[i] < 0) rgb[0] = rgb[1] = rgb[2] = 70;
        break;
      case ColorMode::kGroup:
        CategoryColor(cloud_.group_id[i], rgb);
        if (cloud_.group_id[i] < 0) rgb[0] = rgb[1] = rgb[2] = 70;
        break;
      case ColorMode::kHeight:
        RampColor((cloud_.points_m[i].z() - z_min) / (z_max - z_min), rgb);
        break;
      case ColorMode::kIntensity:
        RampColor(cloud_.intensity[i] / 255.0 * 2.0, rgb);
        break;
    }
    const bool dim = (selected_line_ >= 0 && cloud_.line_id[i] != selected_line_) ||
                     (selected_plane_ >= 0 && cloud_.plane_id[i] != selected_plane_);
    const bool highlight = selected_plane_ >= 0 && cloud_.plane_id[i] == selected_plane_;
    for (int c = 0; c < 3; ++c) {
      int v = rgb[c];
      if (dim) v = v / 4 + 20;
      if (highlight) v = std::min(255, v + 60);
      out[3 * i + c] = static_cast<unsigned char>(v);
    }
  }
  cloud_prop_->ColorsModified();
}

void CloudView::UpdateStatus() {
  const QLocale locale;
  status_->setToolTip(
      tr("Drag: rotate, wheel: zoom, shift-drag: pan, R: reset the view; "
         "click: pick a plane or line, ctrl-click: pick more planes."));
  status_->setText(tr("%1 of %2 points · colour by %3 · R resets the view")
                       .arg(locale.toString(static_cast<qulonglong>(cloud_.points_m.size())),
                            locale.toString(static_cast<qulonglong>(cloud_.total_points)),
                            QString::fromUtf8(ToString(color_mode_))));
}

void CloudView::OnClicked(const QPoint& position, Qt::KeyboardModifiers modifiers) {
  if (cloud_.points_m.empty()) return;
  // The point drawn nearest the click, within half a percent of the window's diagonal.
  const double ratio = view_->devicePixelRatioF();
  const int x = static_cast<int>(position.x() * ratio);
  const int y = static_cast<int>((view_->height() - 1 - position.y()) * ratio);
  const QSize size = view_->PixelSize();
  const int radius = std::max(3, static_cast<int>(0.005 * std::hypot(size.width(), size.height())));
  long id = -1;
  if (showing_preview_) {
    const long preview = preview_prop_->PickPoint(x, y, radius);
    if (preview >= 0) id = preview_display_index_[static_cast<std::size_t>(preview)];
  } else {
    id = cloud_prop_->PickPoint(x, y, radius);
  }
  if (id < 0 || id >= static_cast<long>(cloud_.points_m.size())) return;
  emit pointPicked(static_cast<int>(id), modifiers);
}

}  // namespace boresight::ui
