#include "core/planes/plane_detection_grids.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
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
    out[count] = i;
    count += PlaneDistanceAsPcl(plane, cloud[static_cast<std::size_t>(i)]) < threshold_m ? 1 : 0;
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
      if (PlaneDistanceAsPcl(plane, cloud[static_cast<std::size_t>(position)]) < threshold_m)
        inliers->push_back(position);
    }
  }
  // In ascending order: a few are sorted; many (a sixteenth of the pool or more) are marked
  // and read back in one pass over the pool, which is cheaper than sorting them.
  if (inliers->size() * 16 < cloud.size()) {
    std::sort(inliers->begin(), inliers->end());
    return;
  }
  std::vector<char> marked(cloud.size(), 0);
  for (int position : *inliers) marked[static_cast<std::size_t>(position)] = 1;
  inliers->clear();
  for (std::size_t k = 0; k < marked.size(); ++k) {
    if (marked[k]) inliers->push_back(static_cast<int>(k));
  }
}

std::vector<std::vector<int>> ConnectedPieces(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                              double tolerance_m, std::size_t min_size) {
  const std::size_t n = cloud.size();
  const float tolerance2 = static_cast<float>(tolerance_m * tolerance_m);
  const double inv = 1.0 / tolerance_m;
  constexpr std::uint64_t kAxis = kCellAxisMask;
  // The cells in the order their first point comes, found by key in an open-addressing table
  // (linear probing, load <= 0.5; slot: cell index + 1), and the points grouped by cell with a
  // counting sort: the pieces do not depend on the cells' order (sorting the points by key
  // had been 2.4 % of a ten-minute flight's CPU samples).
  struct Cell {
    std::uint64_t key;
    std::size_t begin, end;
  };
  std::vector<Cell> cells;
  std::size_t table_size = 16;
  while (table_size < 2 * n) table_size *= 2;
  const std::size_t mask = table_size - 1;
  auto slot_of = [&](std::uint64_t key) {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 17) & mask;
  };
  std::vector<std::uint32_t> table(table_size, 0);
  std::vector<std::uint32_t> cell_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    const pcl::PointXYZ& p = cloud[i];
    const std::uint64_t key = CellKey(p.x * inv, p.y * inv, p.z * inv);
    std::size_t slot = slot_of(key);
    while (table[slot] != 0 && cells[table[slot] - 1].key != key) slot = (slot + 1) & mask;
    if (table[slot] == 0) {
      cells.push_back({key, 0, 0});
      table[slot] = static_cast<std::uint32_t>(cells.size());
    }
    cell_of[i] = table[slot] - 1;
    ++cells[cell_of[i]].end;  // the count, for now
  }
  std::size_t filled = 0;
  for (Cell& c : cells) {
    c.begin = filled;
    filled += c.end;
    c.end = c.begin;  // the next place to fill
  }
  std::vector<int> order(n);  // place -> the point's index in `cloud`
  for (std::size_t i = 0; i < n; ++i) order[cells[cell_of[i]].end++] = static_cast<int>(i);
  auto find_cell = [&](std::uint64_t key) -> const Cell* {
    for (std::size_t slot = slot_of(key); table[slot] != 0; slot = (slot + 1) & mask) {
      const Cell& c = cells[table[slot] - 1];
      if (c.key == key) return &c;
    }
    return nullptr;
  };
  // The points in cell order (a cell's points side by side in memory), and the union-find over
  // those places.
  std::vector<pcl::PointXYZ> in_order(n);
  for (std::size_t k = 0; k < n; ++k) in_order[k] = cloud[static_cast<std::size_t>(order[k])];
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
  auto close = [&](std::size_t a, std::size_t b) {
    const pcl::PointXYZ &p = in_order[a], &q = in_order[b];
    const float dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
    return dx * dx + dy * dy + dz * dz <= tolerance2;
  };
  // First each cell's own pairs; then a cell whose points all joined one piece is `whole`,
  // and stays so (pieces only merge).
  std::vector<char> whole(cells.size(), 0);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const Cell& cell = cells[c];
    for (std::size_t a = cell.begin; a < cell.end; ++a) {
      for (std::size_t b = a + 1; b < cell.end; ++b) {
        if (close(a, b)) unite(static_cast<int>(a), static_cast<int>(b));
      }
    }
    const int root = find(static_cast<int>(cell.begin));
    whole[c] = 1;
    for (std::size_t k = cell.begin + 1; k < cell.end && whole[c]; ++k) {
      whole[c] = find(static_cast<int>(k)) == root;
    }
  }
  // Then each pair of neighbouring cells (26 neighbours, each pair once). Two whole cells in
  // different pieces need one close pair to join, so their scan stops at the first; other
  // pairs are scanned in full unless every point of both is already in one piece.
  auto one_piece = [&](const Cell& c1, const Cell& c2) {
    const int root = find(static_cast<int>(c1.begin));
    for (const Cell* c : {&c1, &c2}) {
      for (std::size_t k = c->begin; k < c->end; ++k) {
        if (find(static_cast<int>(k)) != root) return false;
      }
    }
    return true;
  };
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const Cell& cell = cells[c];
    const std::uint64_t x = cell.key & kAxis, y = (cell.key >> 21) & kAxis, z = cell.key >> 42;
    for (std::uint64_t dz = 0; dz < 3; ++dz) {
      for (std::uint64_t dy = 0; dy < 3; ++dy) {
        for (std::uint64_t dx = 0; dx < 3; ++dx) {
          // (v + d - 1) mod 2^21: the neighbour's key as the cells' keys wrap.
          const std::uint64_t other = ((x + dx + kAxis) & kAxis) |
                                      ((y + dy + kAxis) & kAxis) << 21 |
                                      ((z + dz + kAxis) & kAxis) << 42;
          if (other <= cell.key) continue;
          const Cell* near = find_cell(other);
          if (near == nullptr) continue;
          const bool both_whole = whole[c] && whole[static_cast<std::size_t>(near - cells.data())];
          if (both_whole ? find(static_cast<int>(cell.begin)) == find(static_cast<int>(near->begin))
                         : one_piece(cell, *near)) {
            continue;
          }
          bool joined = false;
          for (std::size_t a = cell.begin; a < cell.end && !joined; ++a) {
            for (std::size_t b = near->begin; b < near->end; ++b) {
              if (!close(a, b)) continue;
              unite(static_cast<int>(a), static_cast<int>(b));
              if ((joined = both_whole)) break;
            }
          }
        }
      }
    }
  }
  // Pieces in the order of their first point, each point's index ascending.
  std::vector<int> place_of(n);
  for (std::size_t k = 0; k < n; ++k)
    place_of[static_cast<std::size_t>(order[k])] = static_cast<int>(k);
  std::vector<int> piece_of_root(n, -1);
  std::vector<std::vector<int>> pieces;
  for (std::size_t i = 0; i < n; ++i) {
    int& piece = piece_of_root[static_cast<std::size_t>(find(place_of[i]))];
    if (piece < 0) {
      piece = static_cast<int>(pieces.size());
      pieces.emplace_back();
    }
    pieces[static_cast<std::size_t>(piece)].push_back(static_cast<int>(i));
  }
  pieces.erase(std::remove_if(pieces.begin(), pieces.end(),
                              [&](const std::vector<int>& p) { return p.size() < min_size; }),
               pieces.end());
  return pieces;
}

}  // namespace boresight::detail
