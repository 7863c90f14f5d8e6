#pragma once
// The 3D view's point cloud as a VTK prop drawn by PointSplatter: each render splats the
// points with the active camera on the CPU and draws the image, with its depth, as one quad
// over the renderer's viewport. The trajectory and other actors are hidden behind nearer
// points as they would be behind OpenGL points, and a click picks the point drawn under it.

#include <vtkProp.h>
#include <vtkSmartPointer.h>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "ui/view3d/point_splat.h"

class vtkOpenGLQuadHelper;
class vtkTextureObject;

namespace boresight::ui {

class SplatCloudProp : public vtkProp {
 public:
  static SplatCloudProp* New();

  // The points to draw: `count` x, y, z floats in a row (world frame), kept alive and
  // unchanged by the caller until the next SetPoints (call it again after changing them).
  void SetPoints(const float* xyz, std::size_t count);
  std::size_t point_count() const { return count_; }
  // Their colours (r, g, b bytes per point); after changing them, call ColorsModified.
  std::vector<std::uint8_t>& colors() { return colors_; }
  void ColorsModified();
  void SetDotSize(int pixels);

  // The index of the point drawn nearest pixel (x, y) (window pixels, y up, within the
  // renderer's viewport) in the last render, within `radius_px`; -1 when none.
  long PickPoint(int x, int y, int radius_px) const;

  // vtkProp
  double* GetBounds() override;
  int RenderOpaqueGeometry(vtkViewport* viewport) override;
  vtkTypeBool HasTranslucentPolygonalGeometry() override { return 0; }
  void ReleaseGraphicsResources(vtkWindow* window) override;

 protected:
  SplatCloudProp();
  ~SplatCloudProp() override;

 private:
  SplatCloudProp(const SplatCloudProp&) = delete;
  void operator=(const SplatCloudProp&) = delete;

  const float* positions_ = nullptr;  // the caller's (SetPoints)
  std::size_t count_ = 0;
  std::vector<std::uint8_t> colors_;
  int dot_px_ = 2;
  std::uint64_t points_version_ = 1, colors_version_ = 1;

  // What the last splat was made from (and the colours of the last upload).
  struct Splatted {
    std::array<double, 16> world_to_clip{};
    int width = 0, height = 0, dot_px = 0;
    std::uint64_t points_version = 0;
    bool operator==(const Splatted& o) const {
      return world_to_clip == o.world_to_clip && width == o.width && height == o.height &&
             dot_px == o.dot_px && points_version == o.points_version;
    }
  };
  Splatted splatted_;
  std::uint64_t uploaded_colors_version_ = 0;
  bool uploaded_ = false;
  int viewport_x_ = 0, viewport_y_ = 0;  // the last render's viewport origin, window pixels

  std::uint64_t bounds_version_ = 0;
  double bounds_[6] = {0, 0, 0, 0, 0, 0};

  PointSplatter splatter_;
  SplatImage image_;
  std::vector<std::uint32_t> rgba_;
  std::vector<float> depth_;
  vtkSmartPointer<vtkTextureObject> color_texture_, depth_texture_;
  std::unique_ptr<vtkOpenGLQuadHelper> quad_;

  // The macro takes no semicolon, which clang-format would misread.
  // clang-format off
 public:
  vtkTypeMacro(SplatCloudProp, vtkProp)
};
// clang-format on

}  // namespace boresight::ui
