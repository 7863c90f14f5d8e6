// The 3D view's CPU point renderer: the pixels a dot covers (as OpenGL covers them), the
// nearest point winning, clipping, the same image on any thread count, picking and the
// resolved colour and depth.

#include "ui/view3d/point_splat.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

namespace boresight::ui {
namespace {

// World = clip coordinates, w = 1: x, y, z in [-1, 1] map straight to the image and depth.
const double kIdentity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

std::vector<std::pair<int, int>> CoveredPixels(const SplatImage& image) {
  std::vector<std::pair<int, int>> covered;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      if (image.at(x, y) != SplatImage::kEmpty) covered.emplace_back(x, y);
    }
  }
  return covered;
}

float DepthOf(std::uint64_t key) {
  const auto bits = static_cast<std::uint32_t>(key >> 32);
  float depth;
  std::memcpy(&depth, &bits, sizeof depth);
  return depth;
}

TEST(PointSplatter, DotsCoverThePixelsOpenGLCovers) {
  PointSplatter splatter(1);
  SplatImage image;
  // The image centre is window (5, 5): a 1-pixel point there covers pixel (5, 5) (OpenGL
  // truncates), a 2-pixel one the four pixels whose centres are within 1 of it.
  const float centre[3] = {0.0f, 0.0f, 0.0f};
  splatter.Splat(centre, 1, kIdentity, 10, 10, 1, &image);
  EXPECT_EQ(CoveredPixels(image), (std::vector<std::pair<int, int>>{{5, 5}}));
  splatter.Splat(centre, 1, kIdentity, 10, 10, 2, &image);
  EXPECT_EQ(CoveredPixels(image),
            (std::vector<std::pair<int, int>>{{4, 4}, {5, 4}, {4, 5}, {5, 5}}));
  EXPECT_FLOAT_EQ(DepthOf(image.at(4, 4)), 0.5f);
  // Window (2.7, 8.2) with 3 pixels: centres within 1.5 of it are x 1..3, y 7..9.
  const float off[3] = {2.7f / 5 - 1, 8.2f / 5 - 1, 0.0f};
  splatter.Splat(off, 1, kIdentity, 10, 10, 3, &image);
  const auto covered = CoveredPixels(image);
  ASSERT_EQ(covered.size(), 9u);
  EXPECT_EQ(covered.front(), std::make_pair(1, 7));
  EXPECT_EQ(covered.back(), std::make_pair(3, 9));
}

TEST(PointSplatter, TheNearestPointWinsAndPointsOutsideTheViewAreNotDrawn) {
  PointSplatter splatter(1);
  SplatImage image;
  // Points 0 and 2 at the same pixel, 2 nearer; 1 and 3 at another with the same depth;
  // 4 behind the far plane, 5 beside the view, 6 behind the eye (w < 0).
  const std::vector<float> xyz = {0.05f, 0.05f, 0.5f, -0.5f, -0.5f, 0.0f, 0.05f, 0.05f, -0.5f,
                                  -0.5f, -0.5f, 0.0f, 0.3f,  0.3f,  1.5f, 1.2f,  0.0f,  0.0f};
  splatter.Splat(xyz.data(), 6, kIdentity, 20, 20, 1, &image);
  EXPECT_EQ(image.at(10, 10) & 0xffffffffu, 2u);
  EXPECT_FLOAT_EQ(DepthOf(image.at(10, 10)), 0.25f);
  EXPECT_EQ(image.at(5, 5) & 0xffffffffu, 1u);  // the lower index on equal depth
  EXPECT_EQ(CoveredPixels(image).size(), 2u);
  // A perspective-like matrix whose w is -1 for every point: nothing drawn.
  double behind[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1};
  splatter.Splat(xyz.data(), 6, behind, 20, 20, 1, &image);
  EXPECT_TRUE(CoveredPixels(image).empty());
}

TEST(PointSplatter, TheImageIsTheSameForAnyThreadCount) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.1f, 1.1f);
  const std::size_t n = 900000;  // enough for several chunks
  std::vector<float> xyz(3 * n);
  for (float& v : xyz) v = u(rng);
  // A perspective projection (w grows with distance).
  const double perspective[16] = {1.5, 0, 0, 0, 0, 2.0, 0, 0, 0, 0, -1.2, 0.3, 0, 0, 0.5, 1.0};
  SplatImage one, three;
  PointSplatter(1).Splat(xyz.data(), n, perspective, 320, 240, 2, &one);
  PointSplatter(3).Splat(xyz.data(), n, perspective, 320, 240, 2, &three);
  ASSERT_EQ(one.width(), three.width());
  std::size_t covered = 0;
  for (int y = 0; y < one.height(); ++y) {
    for (int x = 0; x < one.width(); ++x) {
      ASSERT_EQ(one.at(x, y), three.at(x, y)) << x << "," << y;
      covered += one.at(x, y) != SplatImage::kEmpty;
    }
  }
  EXPECT_GT(covered, 320u * 240u / 2);
}

TEST(PointSplatter, PicksTheNearestDrawnPointAndResolvesColourAndDepth) {
  PointSplatter splatter(1);
  SplatImage image;
  const std::vector<float> xyz = {0.0f, 0.0f, 0.0f, 0.5f, 0.0f, 0.2f};  // window (10, 10), (15, 10)
  splatter.Splat(xyz.data(), 2, kIdentity, 20, 20, 1, &image);
  EXPECT_EQ(image.FindPoint(11, 11, 3), 0);
  EXPECT_EQ(image.FindPoint(14, 10, 3), 1);
  EXPECT_EQ(image.FindPoint(10, 16, 3), -1);  // 6 pixels away
  const std::vector<std::uint8_t> rgb = {10, 20, 30, 200, 100, 50};
  std::vector<std::uint32_t> rgba;
  std::vector<float> depth;
  image.Resolve(rgb.data(), 2, &rgba, &depth);
  ASSERT_EQ(rgba.size(), 400u);
  EXPECT_EQ(rgba[10 * 20 + 10], 0xff1e140au);  // bytes r, g, b, a in memory order
  EXPECT_EQ(rgba[10 * 20 + 15], 0xff3264c8u);
  EXPECT_FLOAT_EQ(depth[10 * 20 + 15], 0.6f);
  EXPECT_EQ(rgba[0], 0u);
  EXPECT_EQ(depth[0], 1.0f);
  // A point without a colour (index beyond the colours given) is left out.
  image.Resolve(rgb.data(), 1, &rgba, &depth);
  EXPECT_EQ(rgba[10 * 20 + 15], 0u);
}

}  // namespace
}  // namespace boresight::ui
