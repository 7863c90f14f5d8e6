// The plane detection's spatial helpers (internal to the planes layer), against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <numeric>
#include <random>
#include <vector>

#include "core/planes/plane_detection_grids.h"

namespace boresight {
namespace {

// The connected pieces are those of the graph "closer than the tolerance" (as a brute-force
// union of every close pair finds them): on clouds of planes, gaps, strays and points a
// tolerance apart on cell borders, in any order.
TEST(ConnectedPieces, AreTheComponentsABruteForceSearchFinds) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-6.0f, 6.0f), thin(-0.03f, 0.03f), gap(0.0f, 1.0f);
    pcl::PointCloud<pcl::PointXYZ> cloud;
    const double tolerance = seed == 3 ? 0.5 : 0.8;
    for (int i = 0; i < 2500; ++i) {
      const float x = u(rng), y = u(rng);
      if (std::abs(x) < 1.0f && gap(rng) < 0.9f) continue;  // a gap that some points cross
      cloud.push_back(pcl::PointXYZ(x, y, thin(rng) + (y > 3.0f ? 2.0f : 0.0f)));
    }
    for (int i = 0; i < 40; ++i) cloud.push_back(pcl::PointXYZ(u(rng), u(rng), 10.0f * gap(rng)));
    // Pairs exactly a tolerance apart along an axis, on and off the cells' borders.
    const float t = static_cast<float>(tolerance);
    for (float x0 : {20.0f, 20.0f + 0.5f * t, -20.0f - 0.25f * t}) {
      cloud.push_back(pcl::PointXYZ(x0, 30.0f, 0.0f));
      cloud.push_back(pcl::PointXYZ(x0 + t, 30.0f, 0.0f));
    }
    std::shuffle(cloud.begin(), cloud.end(), rng);
    const std::size_t n = cloud.size();
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    std::function<int(int)> find = [&](int i) {
      return parent[i] == i ? i : parent[i] = find(parent[i]);
    };
    const float t2 = static_cast<float>(tolerance * tolerance);
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = a + 1; b < n; ++b) {
        const float dx = cloud[a].x - cloud[b].x, dy = cloud[a].y - cloud[b].y,
                    dz = cloud[a].z - cloud[b].z;
        if (dx * dx + dy * dy + dz * dz <= t2) {
          const int ra = find(static_cast<int>(a)), rb = find(static_cast<int>(b));
          parent[std::max(ra, rb)] = std::min(ra, rb);
        }
      }
    }
    std::map<int, std::vector<int>> by_root;
    for (std::size_t i = 0; i < n; ++i)
      by_root[find(static_cast<int>(i))].push_back(static_cast<int>(i));
    std::vector<std::vector<int>> expected;
    for (auto& [root, members] : by_root) {
      if (members.size() >= 2) expected.push_back(members);
    }
    std::sort(expected.begin(), expected.end());  // by first index: the order pieces come in
    const std::vector<std::vector<int>> pieces = detail::ConnectedPieces(cloud, tolerance, 2);
    ASSERT_GE(expected.size(), 4u) << "seed " << seed;  // two planes, strays, the pairs
    EXPECT_EQ(pieces, expected) << "seed " << seed;
  }
}

}  // namespace
}  // namespace boresight
