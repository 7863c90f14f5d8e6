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

#include "core/planes/plane_detection_grids.h"
#include "core/planes/plane_model.h"
#include "core/util/error.h"

namespace boresight {
namespace {

using detail::ConnectedPieces;
using detail::SeedCells;
using detail::SeededPlaneModel;
using detail::SelectNearPlane;
using detail::SelectWithinDistance;
using detail::VoxelKeySet;

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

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
    std::vector<std::uint64_t> keys(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d q = (points[i] - origin) * inv;
      keys[i] = detail::CellKey(q.x(), q.y(), q.z());
    }
    constexpr std::size_t kAhead = 16;  // each key's slot fetched this many inserts before
    for (std::size_t i = 0; i < std::min(kAhead, keys.size()); ++i) voxels.Prefetch(keys[i]);
    for (std::uint32_t i = 0; i < points.size(); ++i) {
      if (i + kAhead < keys.size()) voxels.Prefetch(keys[i + kAhead]);
      if (voxels.Insert(keys[i])) remaining.push_back(i);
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

  pcl::SampleConsensusModel<pcl::PointXYZ>::Ptr refit_model;  // local consensus' (below)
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
      // Only refits here (no sampling, so no seed): one model for the whole line, which reads
      // the pool as it is compacted (a model per attempt had copied the pool's indices twice).
      if (!refit_model) refit_model.reset(new SeededPlaneModel(cloud, options.seed));
      model = refit_model;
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
