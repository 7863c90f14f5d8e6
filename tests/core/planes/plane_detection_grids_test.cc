// The plane detection's spatial helpers (internal to the planes layer), against brute force.
#include "core/planes/plane_detection_grids.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <numeric>
#include <random>
#include <vector>

#include "core/planes/plane_model.h"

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

namespace boresight {
namespace {

// The detection's plane model counts the points within a distance, and gives their distances,
// as PCL's own plane model does, to the point and the bit: random clouds of planes and strays,
// random models and index subsets, the threshold often exactly a point's distance as PCL computes
// it (a count that sums the dot product in another order differs there).
TEST(SeededPlaneModel, CountsAndMeasuresAsPclsPlaneModelDoes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-40.0f, 40.0f), noise(-0.1f, 0.1f), unit(-1.0f, 1.0f);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (int i = 0; i < 20000; ++i) {
    const float x = u(rng), y = u(rng);
    const float z = i % 3 == 0 ? u(rng) : (i % 3 == 1 ? noise(rng) : 0.3f * x + noise(rng));
    cloud->push_back(pcl::PointXYZ(x, y, z));
  }
  for (int i = 0; i < 50; ++i)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(i), 0.0f, 0.05f));  // on 0.05
  detail::SeededPlaneModel model(cloud, 3);
  pcl::SampleConsensusModelPlane<pcl::PointXYZ> pcl_model(cloud, false);
  pcl::Indices subset;
  for (std::size_t i = 0; i < cloud->size(); i += 3) subset.push_back(static_cast<int>(i));
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Vector3f n(unit(rng), unit(rng), unit(rng));
    if (trial % 4 == 0) n = Eigen::Vector3f(0.0f, 0.0f, 1.0f);
    n.normalize();
    Eigen::VectorXf coefficients(4);
    coefficients << n.x(), n.y(), n.z(), trial % 4 == 0 ? 0.0f : noise(rng);
    if (trial % 2 == 1) {
      model.setIndices(subset);
      pcl_model.setIndices(subset);
    }
    double threshold = trial % 4 == 0 ? 0.05 : 0.01 + 0.1 * std::abs(unit(rng));
    if (trial % 4 >= 2) {
      std::vector<double> distances;
      pcl_model.getDistancesToModel(coefficients, distances);
      threshold = distances[static_cast<std::size_t>(trial) % distances.size()];
    }
    const std::size_t expected = pcl_model.countWithinDistance(coefficients, threshold);
    EXPECT_EQ(model.countWithinDistance(coefficients, threshold), expected) << "trial " << trial;
    std::vector<double> distances, pcl_distances;
    model.getDistancesToModel(coefficients, distances);
    pcl_model.getDistancesToModel(coefficients, pcl_distances);
    EXPECT_TRUE(distances == pcl_distances) << "trial " << trial;
    checked += expected > 0 ? 1 : 0;
  }
  EXPECT_GT(checked, 150);  // most models count some points
  Eigen::VectorXf invalid(3);
  invalid << 0.0f, 0.0f, 1.0f;
  EXPECT_EQ(model.countWithinDistance(invalid, 0.1), 0u);
}

}  // namespace
}  // namespace boresight
