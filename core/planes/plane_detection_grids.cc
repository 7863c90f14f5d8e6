#include "core/planes/plane_detection_grids.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace boresight::detail {

void SelectWithinDistance(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                          const Eigen::VectorXf& coefficients, double threshold_m,
                          pcl::Indices* inliers) {
  inliers->clear();
  if (coefficients.size() != 4) return;
  const Eigen::Vector4f plane = coefficients.head<4>();
  const int n = static_cast<int>(cloud.size());
  inliers->resize(cloud.size());
  int* out = inliers->data();
  int count = 0;
  for (int i = 0; i < n; ++i) {
    const pcl::PointXYZ& p = cloud[static_cast<std::size_t>(i)];
    const Eigen::Vector4f pt(p.x, p.y, p.z, 1.0f);
    out[count] = i;
    count += std::abs(plane.dot(pt)) < threshold_m ? 1 : 0;
  }
  inliers->resize(static_cast<std::size_t>(count));
}

SeedCells::SeedCells(const std::vector<Eigen::Vector3d>& points,
                     const std::vector<std::uint32_t>& candidates, const Eigen::Vector3d& origin,
                     double cell_m)
    : cell_of_(points.size(), -1) {
  std::unordered_map<std::uint64_t, int> index;
  for (std::uint32_t i : candidates) {
    const Eigen::Vector3d q = (points[i] - origin) / cell_m;
    const std::uint64_t key =
        static_cast<std::uint64_t>(
            static_cast<std::uint32_t>(static_cast<std::int32_t>(std::floor(q.x()))))
            << 32 |
        static_cast<std::uint32_t>(static_cast<std::int32_t>(std::floor(q.y())));
    auto it = index.emplace(key, static_cast<int>(members_.size())).first;
    if (it->second == static_cast<int>(members_.size())) {
      members_.emplace_back();
      bounds_.emplace_back();
    }
    members_[it->second].push_back(i);
    bounds_[it->second].extend(points[i] - origin);
    cell_of_[i] = it->second;
  }
  alive_.assign(members_.size(), 0);
  for (std::size_t c = 0; c < members_.size(); ++c) alive_[c] = members_[c].size();
  failures_.assign(members_.size(), 0);
}

void SelectNearPlane(const SeedCells& cells, const std::vector<char>& in_pool,
                     const std::vector<std::uint32_t>& pool_position,
                     const pcl::PointCloud<pcl::PointXYZ>& cloud,
                     const Eigen::VectorXf& coefficients, double threshold_m,
                     pcl::Indices* inliers) {
  inliers->clear();
  if (coefficients.size() != 4) return;
  const Eigen::Vector4f plane = coefficients.head<4>();
  const Eigen::Vector3d normal = plane.head<3>().cast<double>();
  for (int c = 0; c < cells.count(); ++c) {
    if (cells.alive(c) == 0) continue;
    const Eigen::AlignedBox3d& box = cells.bounds(c);
    const double nearest =
        std::abs(normal.dot(box.center()) + plane[3]) - normal.cwiseAbs().dot(0.5 * box.sizes());
    if (nearest >= threshold_m + kSlabMargin) continue;
    for (std::uint32_t i : cells.Members(c)) {
      if (!in_pool[i]) continue;
      const int position = static_cast<int>(pool_position[i]);
      const pcl::PointXYZ& p = cloud[static_cast<std::size_t>(position)];
      const Eigen::Vector4f pt(p.x, p.y, p.z, 1.0f);
      if (std::abs(plane.dot(pt)) < threshold_m) inliers->push_back(position);
    }
  }
  std::sort(inliers->begin(), inliers->end());
}

std::vector<std::vector<int>> ConnectedPieces(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                              double tolerance_m, std::size_t min_size) {
  const std::size_t n = cloud.size();
  const float tolerance2 = static_cast<float>(tolerance_m * tolerance_m);
  const double inv = 1.0 / tolerance_m;
  auto cell = [&](const pcl::PointXYZ& p, int dx, int dy, int dz) {
    auto axis = [](double v, int d) {
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v)) + d + (1 << 20)) &
             0x1FFFFF;
    };
    return axis(p.x * inv, dx) | axis(p.y * inv, dy) << 21 | axis(p.z * inv, dz) << 42;
  };
  // Points sorted by cell (`keyed`); each cell's range in it.
  std::vector<std::pair<std::uint64_t, int>> keyed(n);
  for (std::size_t i = 0; i < n; ++i) keyed[i] = {cell(cloud[i], 0, 0, 0), static_cast<int>(i)};
  std::sort(keyed.begin(), keyed.end());
  std::unordered_map<std::uint64_t, std::pair<std::size_t, std::size_t>> range;
  range.reserve(n);
  for (std::size_t b = 0; b < n;) {
    std::size_t e = b + 1;
    while (e < n && keyed[e].first == keyed[b].first) ++e;
    range.emplace(keyed[b].first, std::make_pair(b, e));
    b = e;
  }
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  auto unite = [&](int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  auto close = [&](int a, int b) {
    const float dx = cloud[a].x - cloud[b].x, dy = cloud[a].y - cloud[b].y,
                dz = cloud[a].z - cloud[b].z;
    return dx * dx + dy * dy + dz * dz <= tolerance2;
  };
  // Whether every point of two cells already belongs to one piece: then no pair of them can
  // join anything more (most cell pairs, once a plane's cells have grown together).
  auto one_piece = [&](std::pair<std::size_t, std::size_t> r1,
                       std::pair<std::size_t, std::size_t> r2) {
    const int root = find(keyed[r1.first].second);
    for (const auto& r : {r1, r2}) {
      for (std::size_t k = r.first; k < r.second; ++k) {
        if (find(keyed[k].second) != root) return false;
      }
    }
    return true;
  };
  for (const auto& [key, r] : range) {
    const pcl::PointXYZ& any = cloud[keyed[r.first].second];
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const std::uint64_t other = cell(any, dx, dy, dz);
          if (other < key) continue;  // each pair of cells once
          const auto it = range.find(other);
          if (it == range.end() || one_piece(r, it->second)) continue;
          for (std::size_t a = r.first; a < r.second; ++a) {
            for (std::size_t b = other == key ? a + 1 : it->second.first; b < it->second.second;
                 ++b) {
              if (close(keyed[a].second, keyed[b].second)) {
                unite(keyed[a].second, keyed[b].second);
              }
            }
          }
        }
      }
    }
  }
  std::unordered_map<int, std::size_t> piece_of_root;
  std::vector<std::vector<int>> pieces;
  for (std::size_t i = 0; i < n; ++i) {
    const int root = find(static_cast<int>(i));
    auto it = piece_of_root.emplace(root, pieces.size()).first;
    if (it->second == pieces.size()) pieces.emplace_back();
    pieces[it->second].push_back(static_cast<int>(i));
  }
  pieces.erase(std::remove_if(pieces.begin(), pieces.end(),
                              [&](const std::vector<int>& p) { return p.size() < min_size; }),
               pieces.end());
  return pieces;
}

}  // namespace boresight::detail
