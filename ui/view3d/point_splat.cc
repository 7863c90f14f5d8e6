#include "ui/view3d/point_splat.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/util/parallel.h"

namespace boresight::ui {

namespace {

std::uint32_t FloatBits(float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return bits;
}

float BitsFloat(std::uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

// Draws points [begin, end) into `buffer` (width × height keys, already cleared).
void SplatRange(const float* xyz, std::size_t begin, std::size_t end, const float m[16], int width,
                int height, int dot_px, std::uint64_t* buffer) {
  const float half_w = 0.5f * static_cast<float>(width);
  const float half_h = 0.5f * static_cast<float>(height);
  // The first pixel a dot covers: OpenGL covers the pixels whose centres lie within the
  // dot_px square around the point.
  const float corner = 0.5f - 0.5f * static_cast<float>(dot_px);
  for (std::size_t i = begin; i < end; ++i) {
    const float x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
    const float cw = m[12] * x + m[13] * y + m[14] * z + m[15];
    if (!(cw > 0.0f)) continue;
    const float inv_w = 1.0f / cw;
    const float nx = (m[0] * x + m[1] * y + m[2] * z + m[3]) * inv_w;
    const float ny = (m[4] * x + m[5] * y + m[6] * z + m[7]) * inv_w;
    const float nz = (m[8] * x + m[9] * y + m[10] * z + m[11]) * inv_w;
    // OpenGL clips a point by its centre.
    if (!(std::fabs(nx) <= 1.0f && std::fabs(ny) <= 1.0f && std::fabs(nz) <= 1.0f)) continue;
    const int x0 = static_cast<int>(std::floor((nx + 1.0f) * half_w + corner));
    const int y0 = static_cast<int>(std::floor((ny + 1.0f) * half_h + corner));
    const float depth = 0.5f * nz + 0.5f;
    const std::uint64_t key = (static_cast<std::uint64_t>(FloatBits(depth)) << 32) | i;
    const int xa = std::max(x0, 0), xb = std::min(x0 + dot_px, width);
    const int ya = std::max(y0, 0), yb = std::min(y0 + dot_px, height);
    for (int py = ya; py < yb; ++py) {
      std::uint64_t* row = buffer + static_cast<std::size_t>(py) * width;
      for (int px = xa; px < xb; ++px) row[px] = std::min(row[px], key);
    }
  }
}

}  // namespace

long SplatImage::FindPoint(int x, int y, int radius_px) const {
  long best = -1;
  long best_d2 = 0;
  std::uint64_t best_key = kEmpty;
  for (int py = std::max(0, y - radius_px); py <= std::min(height_ - 1, y + radius_px); ++py) {
    for (int px = std::max(0, x - radius_px); px <= std::min(width_ - 1, x + radius_px); ++px) {
      const std::uint64_t key = at(px, py);
      if (key == kEmpty) continue;
      const long d2 = static_cast<long>(px - x) * (px - x) + static_cast<long>(py - y) * (py - y);
      if (d2 > static_cast<long>(radius_px) * radius_px) continue;
      if (best < 0 || d2 < best_d2 || (d2 == best_d2 && key < best_key)) {
        best = static_cast<long>(key & 0xffffffffu);
        best_d2 = d2;
        best_key = key;
      }
    }
  }
  return best;
}

void SplatImage::Resolve(const std::uint8_t* rgb, std::size_t points,
                         std::vector<std::uint32_t>* rgba, std::vector<float>* depth) const {
  const std::size_t pixels = nearest_.size();
  rgba->resize(pixels);
  depth->resize(pixels);
  std::uint32_t* out_rgba = rgba->data();
  float* out_depth = depth->data();
  for (std::size_t p = 0; p < pixels; ++p) {
    const std::uint64_t key = nearest_[p];
    const std::size_t index = key & 0xffffffffu;
    if (key == kEmpty || index >= points) {
      out_rgba[p] = 0;
      out_depth[p] = 1.0f;
      continue;
    }
    const std::uint8_t* c = rgb + 3 * index;
    // Little-endian RGBA bytes in memory, as OpenGL reads GL_RGBA / GL_UNSIGNED_BYTE.
    out_rgba[p] = static_cast<std::uint32_t>(c[0]) | static_cast<std::uint32_t>(c[1]) << 8 |
                  static_cast<std::uint32_t>(c[2]) << 16 | 0xff000000u;
    out_depth[p] = BitsFloat(static_cast<std::uint32_t>(key >> 32));
  }
}

PointSplatter::PointSplatter(int threads) : pool_(std::make_unique<ThreadPool>(threads, 8)) {
  scratch_.resize(pool_->size() - 1);
}

PointSplatter::~PointSplatter() = default;

void PointSplatter::Splat(const float* xyz, std::size_t n, const double world_to_clip[16],
                          int width, int height, int dot_px, SplatImage* image) {
  width = std::max(width, 0);
  height = std::max(height, 0);
  image->width_ = width;
  image->height_ = height;
  const std::size_t pixels = static_cast<std::size_t>(width) * height;
  image->nearest_.resize(pixels);
  float m[16];
  for (int k = 0; k < 16; ++k) m[k] = static_cast<float>(world_to_clip[k]);
  dot_px = std::max(dot_px, 1);
  // Below a few hundred thousand points one thread is quicker than merging images.
  const std::size_t chunks =
      std::min<std::size_t>(pool_->size(), std::max<std::size_t>(1, n / 200000));
  auto buffer_of = [&](std::size_t chunk) {
    if (chunk == 0) return image->nearest_.data();
    std::vector<std::uint64_t>& scratch = scratch_[chunk - 1];
    scratch.resize(pixels);
    return scratch.data();
  };
  pool_->ForEach(chunks, [&](std::size_t chunk, std::size_t) {
    std::uint64_t* buffer = buffer_of(chunk);
    std::fill(buffer, buffer + pixels, SplatImage::kEmpty);
    SplatRange(xyz, n * chunk / chunks, n * (chunk + 1) / chunks, m, width, height, dot_px, buffer);
  });
  if (chunks == 1) return;
  // The nearest key of every buffer, in bands of rows.
  const std::size_t bands = pool_->size();
  pool_->ForEach(bands, [&](std::size_t band, std::size_t) {
    const std::size_t begin = pixels * band / bands, end = pixels * (band + 1) / bands;
    std::uint64_t* out = image->nearest_.data();
    for (std::size_t chunk = 1; chunk < chunks; ++chunk) {
      const std::uint64_t* in = scratch_[chunk - 1].data();
      for (std::size_t p = begin; p < end; ++p) out[p] = std::min(out[p], in[p]);
    }
  });
}

}  // namespace boresight::ui
