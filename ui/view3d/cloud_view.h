#pragma once
// The 3D view of a flight: the georeferenced (display-decimated) cloud, the trajectory as a
// polyline coloured by flight line, and picking. Holds no flight logic: it draws the arrays it
// is given (DisplayCloud) and reports which point was clicked. The cloud is drawn on the CPU
// (SplatCloudProp): a software OpenGL, on a machine without a GPU, would take half a second
// for two million points.

#include <vtkSmartPointer.h>

#include <Eigen/Core>
#include <QWidget>
#include <cstdint>
#include <vector>

class QLabel;
class vtkActor;
class vtkPolyData;
class vtkOrientationMarkerWidget;

namespace boresight::ui {

class SplatCloudProp;
class VtkViewWidget;

enum class ColorMode { kFlightLine, kPlane, kGroup, kHeight, kIntensity };
const char* ToString(ColorMode mode);

// Per-point attributes of the displayed subset. All vectors have points_m.size() entries.
struct DisplayCloud {
  std::vector<Eigen::Vector3f> points_m;  // relative to the view origin, m (local ENU)
  std::vector<int> line_id;               // flight line of the point
  std::vector<int> plane_id;              // global plane index, -1 when in no plane
  std::vector<int> group_id;              // association group, -1 when in none
  std::vector<std::uint8_t> intensity;    // raw intensity 0..255
  std::size_t total_points = 0;           // points in the full clouds (before decimation)
};

// Trajectory samples relative to the view origin, with the flight line or -1 in turns.
struct DisplayTrajectory {
  std::vector<Eigen::Vector3f> positions_m;
  std::vector<int> line_id;
};

// Categorical colour for an id (>= 0), grey for -1. Shared by the 3D view and the charts.
void CategoryColor(int id, unsigned char rgb[3]);

class CloudView : public QWidget {
  Q_OBJECT

 public:
  explicit CloudView(QWidget* parent = nullptr);
  ~CloudView() override;

  // Replaces the cloud; the camera is reset when `reset_camera`.
  void SetCloud(const DisplayCloud& cloud, bool reset_camera);
  // Moves the points only (same count and attributes as the last SetCloud); the fast path for
  // extrinsic sliders. Returns false (and does nothing) on a size mismatch.
  bool UpdatePositions(const std::vector<Eigen::Vector3f>& points_m);
  // Draws some of the display cloud's points at new positions (with the colours of the
  // display points `display_index` names) in place of the whole cloud, until the next
  // UpdatePositions or SetCloud: the extrinsic slider's preview of a cloud too large to
  // redraw while it moves. Indices out of range are drawn grey.
  void ShowPreview(const std::vector<Eigen::Vector3f>& positions_m,
                   const std::vector<std::uint32_t>& display_index);
  bool showing_preview() const { return showing_preview_; }
  std::size_t preview_points() const { return preview_count_; }
  void SetTrajectory(const DisplayTrajectory& trajectory);
  // The profile's section as a rectangle outline in plan (corners relative to the view
  // origin, m), drawn just above the cloud; an empty vector hides it.
  void SetSectionOutline(const std::vector<Eigen::Vector2f>& corners_m);
  void SetColorMode(ColorMode mode);
  ColorMode color_mode() const { return color_mode_; }
  // Highlights one flight line (others dimmed); -1 clears.
  void SetSelectedLine(int line_id);
  void SetSelectedPlane(int plane_id);
  void ResetCamera();

  VtkViewWidget* vtk_widget() const { return view_; }
  std::size_t drawn_points() const { return cloud_.points_m.size(); }
  const DisplayCloud& cloud() const { return cloud_; }

 signals:
  // A displayed point was clicked: its index in DisplayCloud.
  void pointPicked(int index, Qt::KeyboardModifiers modifiers);

 private:
  void Recolor();
  void UpdateStatus();
  void EndPreview();
  void OnClicked(const QPoint& position, Qt::KeyboardModifiers modifiers);

  VtkViewWidget* view_ = nullptr;
  QLabel* status_ = nullptr;
  DisplayCloud cloud_;
  ColorMode color_mode_ = ColorMode::kFlightLine;
  int selected_line_ = -1;
  int selected_plane_ = -1;
  vtkSmartPointer<SplatCloudProp> cloud_prop_;
  vtkSmartPointer<SplatCloudProp> preview_prop_;
  std::vector<Eigen::Vector3f> preview_points_m_;     // what preview_prop_ draws
  std::vector<std::uint32_t> preview_display_index_;  // the display point of each preview point
  std::size_t preview_count_ = 0;
  bool showing_preview_ = false;
  vtkSmartPointer<vtkPolyData> trajectory_data_;
  vtkSmartPointer<vtkActor> trajectory_actor_;
  vtkSmartPointer<vtkPolyData> section_data_;
  vtkSmartPointer<vtkActor> section_actor_;
  vtkSmartPointer<vtkOrientationMarkerWidget> orientation_marker_;
  bool orientation_marker_initialized_ = false;
};

}  // namespace boresight::ui
