#pragma once
// Draws a point cloud as square dots into a depth-tested image on the CPU: the 3D view's cloud
// renderer (SplatCloudProp puts the image into the VTK scene). A software OpenGL (Mesa's
// llvmpipe, on machines without a GPU) takes about 0.3 µs per point whatever the window size,
// half a second for the 2 M points the view can show; this takes about 12 ns per point on one
// core (boresight_bench_splat: 2 M points, 23 ms on one thread, 12 ms on two). Free of Qt and
// VTK.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace boresight {
class ThreadPool;
}

namespace boresight::ui {

// What a splat leaves per pixel: the nearest point's window depth and index.
class SplatImage {
 public:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

  int width() const { return width_; }
  int height() const { return height_; }
  // Pixel (x, y), y up from the bottom row (OpenGL's window coordinates): the float bits of
  // the window depth (0 near .. 1 far) << 32 | the point's index, or kEmpty.
  std::uint64_t at(int x, int y) const {
    return nearest_[static_cast<std::size_t>(y) * width_ + x];
  }
  // The index of the point drawn nearest to pixel (x, y) within `radius_px` (by distance in
  // the image, then depth), or -1.
  long FindPoint(int x, int y, int radius_px) const;
  // Each pixel's RGBA (the point's colour from `rgb`, 3 bytes per point, alpha 255; 0 where
  // no point) and window depth (1 where none), bottom row first: OpenGL's texture layout.
  void Resolve(const std::uint8_t* rgb, std::size_t points, std::vector<std::uint32_t>* rgba,
               std::vector<float>* depth) const;

 private:
  friend class PointSplatter;
  int width_ = 0, height_ = 0;
  std::vector<std::uint64_t> nearest_;
};

class PointSplatter {
 public:
  // `threads` 0: one per core (at most 8).
  explicit PointSplatter(int threads = 0);
  ~PointSplatter();
  PointSplatter(const PointSplatter&) = delete;
  PointSplatter& operator=(const PointSplatter&) = delete;

  // Projects `n` points (x, y, z floats, world frame) with `world_to_clip` (4 × 4, row-major,
  // column vectors: OpenGL's clip coordinates, as VTK's composite projection matrix) into a
  // `width` × `height` image and draws each as a `dot_px` × `dot_px` square, as OpenGL draws
  // a point of that size; points outside the view volume are not drawn. The nearest point
  // wins a pixel (the lower index on equal depth), so the image is the same for any thread
  // count.
  void Splat(const float* xyz, std::size_t n, const double world_to_clip[16], int width, int height,
             int dot_px, SplatImage* image);

 private:
  std::unique_ptr<ThreadPool> pool_;
  std::vector<std::vector<std::uint64_t>> scratch_;  // a depth-index buffer per extra thread
};

}  // namespace boresight::ui
