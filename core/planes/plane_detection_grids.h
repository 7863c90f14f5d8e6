#pragma once
// The spatial helpers of plane detection (internal to the planes layer; plane_detection.cc
// uses them): the first point per voxel, local consensus's seed cells, the selection of a
// model's inliers among the cells its slab reaches, and the connected pieces of a plane's
// inliers.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/planes/plane_detection.h"

namespace boresight::detail {

// The key of the cell holding a point whose coordinates are already in cells (coordinate /
// cell size): 21 bits per axis, wrapping at +-2^20 cells.
constexpr std::uint64_t kCellAxisMask = 0x1FFFFF;
inline std::uint64_t CellAxis(double v) {
  return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v)) + (1 << 20)) &
         kCellAxisMask;
}
inline std::uint64_t CellKey(double x, double y, double z) {
  return CellAxis(x) | CellAxis(y) << 21 | CellAxis(z) << 42;
}

// A set of voxel keys (below 2^63) for the first point per voxel: open addressing with linear
// probing in a power-of-two table at most half full (a node-based hash map had taken most of
// the detection's own time on a line of a million points).
class VoxelKeySet {
 public:
  explicit VoxelKeySet(std::size_t at_most) {
    std::size_t size = 16;
    while (size < 2 * at_most) size *= 2;
    slots_.assign(size, kEmpty);
    mask_ = size - 1;
  }
  // Starts loading the slot `key` will be looked up in (for an Insert a few keys later: the
  // set is far larger than the cache, and its slots are read at random).
  void Prefetch(std::uint64_t key) const { __builtin_prefetch(&slots_[Hash(key) & mask_], 1); }
  // True when `key` was not in the set (and is now).
  bool Insert(std::uint64_t key) {
    for (std::size_t s = Hash(key) & mask_;; s = (s + 1) & mask_) {
      if (slots_[s] == key) return false;
      if (slots_[s] == kEmpty) {
        slots_[s] = key;
        return true;
      }
    }
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  static std::size_t Hash(std::uint64_t key) {
    key ^= key >> 31;
    key *= 0x9E3779B97F4A7C15ull;
    return static_cast<std::size_t>(key ^ (key >> 29));
  }
  std::vector<std::uint64_t> slots_;
  std::size_t mask_ = 0;
};

// Far enough beyond a plane's slab that rounding cannot put a cell's point inside it, m.
constexpr double kSlabMargin = 1e-3;

// |a x + b y + c z + d| for the plane (a, b, c, d), in float and summed as PCL's four-wide dot
// product sums it, (a x + c z) + (b y + d): the same bits as PCL's plane model gives (in a
// build without fused multiply-adds, as the default x86-64 one;
// SeededPlaneModel.CountsAndMeasuresAsPclsPlaneModelDoes checks it). Written out, not as a
// dot product of a four-vector made per point, whose copy through the stack stalls the load
// after it.
inline float PlaneDistanceAsPcl(const Eigen::Vector4f& plane, const pcl::PointXYZ& p) {
  const float ax = plane[0] * p.x, by = plane[1] * p.y, cz = plane[2] * p.z;
  return std::abs((ax + cz) + (by + plane[3]));
}

// The indices of `cloud`'s points closer than `threshold_m` to the plane `coefficients`
// (a, b, c, d: unit normal and offset), computed as PCL's
// SampleConsensusModelPlane::selectWithinDistance computes them but without its per-inlier
// distance list (the demo's and recommended's calibrations are the same bits with either). A
// model of another size selects nothing.
void SelectWithinDistance(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                          const Eigen::VectorXf& coefficients, double threshold_m,
                          pcl::Indices* inliers);

// The candidates grouped by square cells of the local horizontal plane (local consensus):
// the cell with the most remaining candidates seeds the next plane.
class SeedCells {
 public:
  SeedCells(const std::vector<Eigen::Vector3d>& points,
            const std::vector<std::uint32_t>& candidates, const Eigen::Vector3d& origin,
            double cell_m);
  // The cell with the most remaining candidates (the first such cell on ties), -1 when none
  // that has failed fewer than kCellMaxFailedFits times has `min_points`.
  int Best(std::size_t min_points) const {
    int best = -1;
    for (std::size_t c = 0; c < alive_.size(); ++c) {
      if (failures_[c] < kCellMaxFailedFits && alive_[c] >= min_points &&
          (best < 0 || alive_[c] > alive_[best])) {
        best = static_cast<int>(c);
      }
    }
    return best;
  }
  const std::vector<std::uint32_t>& Members(int cell) const { return members_[cell]; }
  void Remove(std::uint32_t point) { --alive_[cell_of_[point]]; }
  void Failed(int cell) { ++failures_[cell]; }
  int count() const { return static_cast<int>(members_.size()); }
  std::size_t alive(int cell) const { return alive_[cell]; }
  // The bounds of the cell's candidates relative to the detection's origin, m.
  const Eigen::AlignedBox3d& bounds(int cell) const { return bounds_[cell]; }

 private:
  std::vector<int> cell_of_;                         // by point index, -1 = not a candidate
  std::vector<std::vector<std::uint32_t>> members_;  // point indices, ascending
  std::vector<Eigen::AlignedBox3d> bounds_;
  std::vector<std::size_t> alive_;  // remaining candidates per cell
  std::vector<int> failures_;       // per cell: fits that gave no plane
};

// SelectWithinDistance among the pool of a local-consensus detection, looking only at the cells
// whose candidates' bounds reach the plane's slab: the pool positions (`pool_position`, by
// point index) of the pool's points (`in_pool`) closer than `threshold_m` to the plane, in
// ascending order, which are the inliers a scan of the whole pool (`cloud`) finds.
void SelectNearPlane(const SeedCells& cells, const std::vector<char>& in_pool,
                     const std::vector<std::uint32_t>& pool_position,
                     const pcl::PointCloud<pcl::PointXYZ>& cloud,
                     const Eigen::VectorXf& coefficients, double threshold_m,
                     pcl::Indices* inliers);

// The connected pieces of `cloud`: points closer than `tolerance_m` are connected (as PCL's
// Euclidean cluster extraction, found through a grid of cells of that side). Pieces of fewer
// than `min_size` points are left out; each piece's indices ascend.
std::vector<std::vector<int>> ConnectedPieces(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                              double tolerance_m, std::size_t min_size);

}  // namespace boresight::detail
