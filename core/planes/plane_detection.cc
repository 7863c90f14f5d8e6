#include "core/planes/plane_detection.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/lmeds.h>
#include <pcl/sample_consensus/mlesac.h>
#include <pcl/sample_consensus/msac.h>
#include <pcl/sample_consensus/prosac.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/rmsac.h>
#include <pcl/sample_consensus/rransac.h>
#include <pcl/sample_consensus/sac_model_plane.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numeric>
#include <sstream>
#include <unordered_map>

#include "core/util/error.h"

namespace boresight {
namespace {

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// The plane model with an explicit seed (PCL seeds its generator with a constant or the
// clock; the generator is a protected member).
class SeededPlaneModel : public pcl::SampleConsensusModelPlane<pcl::PointXYZ> {
 public:
  SeededPlaneModel(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, std::uint32_t seed)
      : pcl::SampleConsensusModelPlane<pcl::PointXYZ>(cloud, false) {
    rng_alg_.seed(seed);
  }
};

std::unique_ptr<pcl::SampleConsensus<pcl::PointXYZ>> MakeEstimator(
    SacMethod method, const pcl::SampleConsensusModel<pcl::PointXYZ>::Ptr& model) {
  using P = pcl::PointXYZ;
  switch (method) {
    case SacMethod::kRansac:
      return std::make_unique<pcl::RandomSampleConsensus<P>>(model);
    case SacMethod::kLmeds:
      return std::make_unique<pcl::LeastMedianSquares<P>>(model);
    case SacMethod::kMsac:
      return std::make_unique<pcl::MEstimatorSampleConsensus<P>>(model);
    // PCL 1.13's randomized pretest draws a set of distinct indices in a loop that does not end
    // on this platform for more than one point; a one-point pretest keeps it finite.
    case SacMethod::kRransac: {
      auto e = std::make_unique<pcl::RandomizedRandomSampleConsensus<P>>(model);
      e->setFractionNrPretest(100.0 / std::max<std::size_t>(1, model->getIndices()->size()));
      return e;
    }
    case SacMethod::kRmsac: {
      auto e = std::make_unique<pcl::RandomizedMEstimatorSampleConsensus<P>>(model);
      e->setFractionNrPretest(100.0 / std::max<std::size_t>(1, model->getIndices()->size()));
      return e;
    }
    case SacMethod::kMlesac:
      return std::make_unique<pcl::MaximumLikelihoodSampleConsensus<P>>(model);
    case SacMethod::kProsac:
      return std::make_unique<pcl::ProgressiveSampleConsensus<P>>(model);
  }
  return nullptr;
}

// The estimator of options.method on `model`, with the options' threshold and iterations.
std::unique_ptr<pcl::SampleConsensus<pcl::PointXYZ>> ConfiguredEstimator(
    const PlaneDetectionOptions& options,
    const pcl::SampleConsensusModel<pcl::PointXYZ>::Ptr& model) {
  auto estimator = MakeEstimator(options.method, model);
  estimator->setDistanceThreshold(options.distance_threshold_m);
  estimator->setMaxIterations(options.max_iterations);
  estimator->setProbability(kSacProbability);
  return estimator;
}

// Local consensus: refits of a cell's model on its inliers among the whole line, at most.
constexpr int kMaxGlobalRefits = 4;

// The indices of `cloud`'s points closer than `threshold_m` to the plane `coefficients`
// (a, b, c, d: unit normal and offset): PCL's SampleConsensusModelPlane::selectWithinDistance
// with the same arithmetic (the same inliers), without its per-inlier distance list. A model
// of another size selects nothing.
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

// Runs the sample consensus on `cloud` and refits its model by least squares on its inliers
// there. False when the estimator finds no plane with at least `min_points` inliers.
bool ConsensusPlane(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud,
                    const PlaneDetectionOptions& options, std::uint32_t seed,
                    pcl::SampleConsensusModel<pcl::PointXYZ>::Ptr* model,
                    Eigen::VectorXf* coefficients, pcl::Indices* inliers) {
  model->reset(new SeededPlaneModel(cloud, seed));
  auto estimator = ConfiguredEstimator(options, *model);
  if (!estimator->computeModel()) return false;
  estimator->getInliers(*inliers);
  estimator->getModelCoefficients(*coefficients);
  if (coefficients->size() == 4) {
    Eigen::VectorXf refined;
    (*model)->optimizeModelCoefficients(*inliers, *coefficients, refined);
    *coefficients = refined;
  }
  return coefficients->size() == 4 &&
         inliers->size() >= static_cast<std::size_t>(options.min_points);
}

// The connected pieces of `cloud`: points closer than `tolerance_m` are connected (as PCL's
// Euclidean cluster extraction, found through a grid of cells of that side). Pieces of fewer
// than `min_size` points are left out; each piece's indices ascend.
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

// The candidates grouped by square cells of the local horizontal plane (local consensus):
// the cell with the most remaining candidates seeds the next plane.
class SeedCells {
 public:
  SeedCells(const std::vector<Eigen::Vector3d>& points,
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

}  // namespace

const char* ToString(SacMethod method) {
  switch (method) {
    case SacMethod::kRansac:
      return "RANSAC";
    case SacMethod::kLmeds:
      return "LMEDS";
    case SacMethod::kMsac:
      return "MSAC";
    case SacMethod::kRransac:
      return "RRANSAC";
    case SacMethod::kRmsac:
      return "RMSAC";
    case SacMethod::kMlesac:
      return "MLESAC";
    case SacMethod::kProsac:
      return "PROSAC";
  }
  return "?";
}

SacMethod SacMethodFromString(const std::string& name) {
  const std::string n = Upper(name);
  for (SacMethod m : {SacMethod::kRansac, SacMethod::kLmeds, SacMethod::kMsac, SacMethod::kRransac,
                      SacMethod::kRmsac, SacMethod::kMlesac, SacMethod::kProsac}) {
    if (n == ToString(m)) return m;
  }
  throw Error("unknown sample consensus method '" + name +
              "' (valid: RANSAC, LMEDS, MSAC, RRANSAC, RMSAC, MLESAC, PROSAC)");
}

void PlaneDetectionOptions::Check() const {
  Require(distance_threshold_m > 0 && std::isfinite(distance_threshold_m),
          "planes.distance_threshold_m must be > 0");
  Require(max_iterations >= 1, "planes.max_iterations must be >= 1");
  Require(min_points >= 3, "planes.min_points must be >= 3");
  Require(max_planes >= 1, "planes.max_planes must be >= 1");
  Require(voxel_size_m >= 0, "planes.voxel_size_m must be >= 0");
  Require(cluster_tolerance_m > 0, "planes.cluster_tolerance_m must be > 0");
  Require(min_extent_m >= 0, "planes.min_extent_m must be >= 0");
  Require(max_rms_m > 0, "planes.max_rms_m must be > 0");
  Require(stop_fraction >= 0 && stop_fraction < 1, "planes.stop_fraction must be in [0, 1)");
  Require(max_failed_attempts >= 1, "planes.max_failed_attempts must be >= 1");
  Require(threads >= 0, "planes.threads must be >= 0 (0 = one per core)");
  Require(consensus_cell_m == 0 || (consensus_cell_m > 0 && std::isfinite(consensus_cell_m)),
          "planes.consensus_cell_m must be 0 (the whole line) or > 0");
}

std::string PlaneDetectionResult::BriefReport() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(3);
  s << "line " << line_id << ": " << planes.size() << " planes, " << points_in_planes << " of "
    << input_points << " points\n";
  for (const DetectedPlane& p : planes) {
    s << "  plane " << p.plane_index << ": n = (" << p.normal_in_local.x() << ", "
      << p.normal_in_local.y() << ", " << p.normal_in_local.z() << "), d = " << p.offset_m << " m, "
      << p.point_indices.size() << " points, " << p.extent_major_m << " x " << p.extent_minor_m
      << " m, rms " << p.rms_m * 1000 << " mm\n";
  }
  return s.str();
}

void FitPlane(const std::vector<Eigen::Vector3d>& points, const std::vector<std::uint32_t>& indices,
              DetectedPlane* plane) {
  Require(indices.size() >= 3, "FitPlane: fewer than 3 points");
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::uint32_t i : indices) {
    mean += points[i];
    lo = lo.cwiseMin(points[i]);
    hi = hi.cwiseMax(points[i]);
  }
  mean /= static_cast<double>(indices.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::uint32_t i : indices) {
    const Eigen::Vector3d d = points[i] - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  // Canonical sign: the largest component positive-ish (up for horizontal planes).
  int k = 0;
  n.cwiseAbs().maxCoeff(&k);
  if (n(k) < 0) n = -n;
  if (std::abs(n.z()) > 0.3 && n.z() < 0) n = -n;
  plane->normal_in_local = n;
  plane->offset_m = n.dot(mean);
  plane->centroid_in_local_m = mean;
  plane->min_in_local_m = lo;
  plane->max_in_local_m = hi;
  const Eigen::Vector3d a1 = eig.eigenvectors().col(2), a2 = eig.eigenvectors().col(1);
  double min1 = 1e300, max1 = -1e300, min2 = 1e300, max2 = -1e300, sum2 = 0;
  for (std::uint32_t i : indices) {
    const Eigen::Vector3d d = points[i] - mean;
    const double u = d.dot(a1), v = d.dot(a2), w = d.dot(n);
    min1 = std::min(min1, u);
    max1 = std::max(max1, u);
    min2 = std::min(min2, v);
    max2 = std::max(max2, v);
    sum2 += w * w;
  }
  plane->extent_major_m = max1 - min1;
  plane->extent_minor_m = max2 - min2;
  plane->rms_m = std::sqrt(sum2 / indices.size());
  plane->point_indices = indices;
}

PlaneDetectionResult DetectPlanes(const std::vector<Eigen::Vector3d>& points, int line_id,
                                  const PlaneDetectionOptions& options, ProgressSink* progress) {
  options.Check();
  PlaneDetectionResult result;
  result.line_id = line_id;
  result.input_points = points.size();
  if (points.size() < static_cast<std::size_t>(options.min_points)) return result;

  // Candidate indices (optionally thinned by a voxel grid), relative to the centroid so that
  // PCL's floats keep millimetres.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (const auto& p : points) origin += p;
  origin /= static_cast<double>(points.size());
  std::vector<std::uint32_t> remaining;
  remaining.reserve(points.size());
  if (options.voxel_size_m > 0) {
    VoxelKeySet voxels(points.size());
    const double inv = 1.0 / options.voxel_size_m;
    for (std::uint32_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d q = (points[i] - origin) * inv;
      auto axis = [](double v) {
        return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v)) + (1 << 20)) &
               0x1FFFFF;
      };
      const std::uint64_t key = axis(q.x()) | axis(q.y()) << 21 | axis(q.z()) << 42;
      if (voxels.Insert(key)) remaining.push_back(i);
    }
  } else {
    remaining.resize(points.size());
    std::iota(remaining.begin(), remaining.end(), 0u);
  }
  const std::size_t stop_below = std::max<std::size_t>(
      options.min_points, static_cast<std::size_t>(options.stop_fraction * remaining.size()));

  // Local consensus: seed cells, and which candidates are still in the pool.
  const bool local = options.consensus_cell_m > 0;
  std::unique_ptr<SeedCells> cells;
  std::vector<char> in_pool;
  std::vector<std::uint32_t> pool_position;  // by point index: its place in `remaining`
  if (local) {
    cells = std::make_unique<SeedCells>(points, remaining, origin, options.consensus_cell_m);
    in_pool.assign(points.size(), 0);
    pool_position.assign(points.size(), 0);
    for (std::size_t k = 0; k < remaining.size(); ++k) {
      in_pool[remaining[k]] = 1;
      pool_position[remaining[k]] = static_cast<std::uint32_t>(k);
    }
  }
  auto to_pcl = [&](std::uint32_t i) {
    const Eigen::Vector3d q = points[i] - origin;
    return pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()),
                         static_cast<float>(q.z()));
  };

  // The pool as PCL points (relative to the origin, single precision), in the order of
  // `remaining`: compacted with it as planes take their inliers.
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(remaining.size());
  for (std::size_t k = 0; k < remaining.size(); ++k) (*cloud)[k] = to_pcl(remaining[k]);

  int attempts = 0;
  int failed_in_a_row = 0;
  const int max_attempts = 3 * options.max_planes;
  while (remaining.size() >= stop_below &&
         static_cast<int>(result.planes.size()) < options.max_planes && attempts < max_attempts &&
         (local || failed_in_a_row < options.max_failed_attempts)) {
    ++attempts;
    if (progress != nullptr) {
      if (progress->IsCancelRequested()) throw Cancelled{};
      // The furthest of the three ends in sight, so that the fraction moves with every fit.
      const double fraction = std::max(
          {static_cast<double>(result.planes.size()) / options.max_planes,
           static_cast<double>(attempts - 1) / max_attempts,
           local ? 0.0 : static_cast<double>(failed_in_a_row) / options.max_failed_attempts});
      progress->Update("line " + std::to_string(line_id) + ": detecting planes", fraction);
    }
    const std::size_t planes_before = result.planes.size();
    const std::uint32_t attempt_seed = options.seed + static_cast<std::uint32_t>(attempts);
    pcl::SampleConsensusModel<pcl::PointXYZ>::Ptr model;
    Eigen::VectorXf coefficients;
    pcl::Indices inliers;
    int seed_cell = -1;
    if (local) {
      // The model comes from the fullest seed cell; its inliers are then selected among the
      // whole pool, so that a plane larger than a cell is found whole.
      seed_cell = cells->Best(static_cast<std::size_t>(options.min_points));
      if (seed_cell < 0) break;
      pcl::PointCloud<pcl::PointXYZ>::Ptr cell_cloud(new pcl::PointCloud<pcl::PointXYZ>);
      for (std::uint32_t i : cells->Members(seed_cell)) {
        if (in_pool[i]) cell_cloud->push_back(to_pcl(i));
      }
      pcl::SampleConsensusModel<pcl::PointXYZ>::Ptr cell_model;
      pcl::Indices cell_inliers;
      if (!ConsensusPlane(cell_cloud, options, attempt_seed, &cell_model, &coefficients,
                          &cell_inliers)) {
        cells->Failed(seed_cell);
        continue;
      }
      model.reset(new SeededPlaneModel(cloud, attempt_seed));
      SelectNearPlane(*cells, in_pool, pool_position, *cloud, coefficients,
                      options.distance_threshold_m, &inliers);
      // Refitted on all its inliers and inliers again while that gains points (a plane larger
      // than the cell, slightly bent or warped by wrong extrinsics, is taken as a whole-line
      // fit would take it).
      for (int refit = 0; refit < kMaxGlobalRefits && inliers.size() >= 3; ++refit) {
        Eigen::VectorXf refined;
        pcl::Indices more;
        model->optimizeModelCoefficients(inliers, coefficients, refined);
        SelectNearPlane(*cells, in_pool, pool_position, *cloud, refined,
                        options.distance_threshold_m, &more);
        const bool gained = more.size() > inliers.size();
        inliers.swap(more);
        coefficients = refined;
        if (!gained) break;
      }
      if (inliers.size() < static_cast<std::size_t>(options.min_points)) {
        cells->Failed(seed_cell);
        continue;
      }
    } else {
      model.reset(new SeededPlaneModel(cloud, attempt_seed));
      auto estimator = ConfiguredEstimator(options, model);
      if (!estimator->computeModel()) break;
      estimator->getInliers(inliers);
      estimator->getModelCoefficients(coefficients);
      if (coefficients.size() == 4) {
        // Least-squares refit of the model on its inliers, then inliers again.
        Eigen::VectorXf refined;
        model->optimizeModelCoefficients(inliers, coefficients, refined);
        SelectWithinDistance(*cloud, refined, options.distance_threshold_m, &inliers);
      }
      if (inliers.size() < static_cast<std::size_t>(options.min_points)) break;
    }

    // Connected pieces of the inliers, largest first (ties: the first index).
    pcl::PointCloud<pcl::PointXYZ> inlier_cloud;
    inlier_cloud.resize(inliers.size());
    for (std::size_t k = 0; k < inliers.size(); ++k) inlier_cloud[k] = (*cloud)[inliers[k]];
    std::vector<std::vector<int>> pieces = ConnectedPieces(
        inlier_cloud, options.cluster_tolerance_m, static_cast<std::size_t>(options.min_points));
    std::sort(pieces.begin(), pieces.end(),
              [](const std::vector<int>& a, const std::vector<int>& b) {
                return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
              });
    for (const auto& piece : pieces) {
      if (static_cast<int>(result.planes.size()) >= options.max_planes) break;
      std::vector<std::uint32_t> indices;
      indices.reserve(piece.size());
      for (int k : piece) indices.push_back(remaining[inliers[k]]);
      std::sort(indices.begin(), indices.end());
      DetectedPlane plane;
      FitPlane(points, indices, &plane);
      if (plane.extent_minor_m < options.min_extent_m || plane.rms_m > options.max_rms_m) continue;
      plane.line_id = line_id;
      plane.plane_index = static_cast<int>(result.planes.size());
      result.points_in_planes += plane.point_indices.size();
      result.planes.push_back(std::move(plane));
    }
    // All inliers of the model leave the pool (also unclustered stragglers).
    std::vector<char> used(remaining.size(), 0);
    for (int k : inliers) used[k] = 1;
    std::vector<std::uint32_t> next;
    next.reserve(remaining.size() - inliers.size());
    std::size_t kept = 0;
    for (std::size_t k = 0; k < remaining.size(); ++k) {
      if (used[k]) continue;
      if (local) pool_position[remaining[k]] = static_cast<std::uint32_t>(kept);
      next.push_back(remaining[k]);
      (*cloud)[kept++] = (*cloud)[k];
    }
    cloud->resize(kept);
    if (local) {
      for (int k : inliers) {
        in_pool[remaining[k]] = 0;
        cells->Remove(remaining[k]);
      }
      if (result.planes.size() == planes_before) cells->Failed(seed_cell);
    }
    remaining.swap(next);
    failed_in_a_row = result.planes.size() > planes_before ? 0 : failed_in_a_row + 1;
  }
  return result;
}

}  // namespace boresight
