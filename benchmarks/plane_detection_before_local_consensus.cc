#include "benchmarks/plane_detection_before_local_consensus.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_plane.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

namespace boresight::bench {
namespace {

// The plane model with an explicit seed (its generator is a protected member).
class SeededPlaneModel : public pcl::SampleConsensusModelPlane<pcl::PointXYZ> {
 public:
  SeededPlaneModel(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, std::uint32_t seed)
      : pcl::SampleConsensusModelPlane<pcl::PointXYZ>(cloud, false) {
    rng_alg_.seed(seed);
  }
};

// The first point of every voxel (relative to `origin`), in point order.
std::vector<std::uint32_t> FirstPointPerVoxel(const std::vector<Eigen::Vector3d>& points,
                                              const Eigen::Vector3d& origin, double voxel_m) {
  std::vector<std::uint32_t> kept;
  kept.reserve(points.size());
  std::unordered_map<std::uint64_t, std::uint32_t> voxel;
  const double inv = 1.0 / voxel_m;
  auto axis = [](double v) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v)) + (1 << 20)) &
           0x1FFFFF;
  };
  for (std::uint32_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d q = (points[i] - origin) * inv;
    const std::uint64_t key = axis(q.x()) | axis(q.y()) << 21 | axis(q.z()) << 42;
    if (voxel.emplace(key, i).second) kept.push_back(i);
  }
  return kept;
}

}  // namespace

PlaneDetectionResult DetectPlanesBeforeLocalConsensus(const std::vector<Eigen::Vector3d>& points,
                                                      int line_id,
                                                      const PlaneDetectionOptions& options) {
  options.Check();
  PlaneDetectionResult result;
  result.line_id = line_id;
  result.input_points = points.size();
  if (points.size() < static_cast<std::size_t>(options.min_points)) return result;
  // Relative to the centroid, so that PCL's floats keep millimetres.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (const auto& p : points) origin += p;
  origin /= static_cast<double>(points.size());
  std::vector<std::uint32_t> remaining;
  if (options.voxel_size_m > 0) {
    remaining = FirstPointPerVoxel(points, origin, options.voxel_size_m);
  } else {
    remaining.resize(points.size());
    std::iota(remaining.begin(), remaining.end(), 0u);
  }
  const std::size_t stop_below = std::max<std::size_t>(
      options.min_points, static_cast<std::size_t>(options.stop_fraction * remaining.size()));

  int attempts = 0, failed_in_a_row = 0;
  const int max_attempts = 3 * options.max_planes;
  while (remaining.size() >= stop_below &&
         static_cast<int>(result.planes.size()) < options.max_planes && attempts < max_attempts &&
         failed_in_a_row < options.max_failed_attempts) {
    ++attempts;
    const std::size_t planes_before = result.planes.size();
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->resize(remaining.size());
    for (std::size_t k = 0; k < remaining.size(); ++k) {
      const Eigen::Vector3f q = (points[remaining[k]] - origin).cast<float>();
      (*cloud)[k] = pcl::PointXYZ(q.x(), q.y(), q.z());
    }
    pcl::SampleConsensusModel<pcl::PointXYZ>::Ptr model(
        new SeededPlaneModel(cloud, options.seed + static_cast<std::uint32_t>(attempts)));
    pcl::RandomSampleConsensus<pcl::PointXYZ> estimator(model);
    estimator.setDistanceThreshold(options.distance_threshold_m);
    estimator.setMaxIterations(options.max_iterations);
    estimator.setProbability(kSacProbability);
    if (!estimator.computeModel()) break;
    pcl::Indices inliers;
    estimator.getInliers(inliers);
    Eigen::VectorXf coefficients;
    estimator.getModelCoefficients(coefficients);
    if (coefficients.size() == 4) {
      // Least-squares refit of the model on its inliers, then inliers again.
      Eigen::VectorXf refined;
      model->optimizeModelCoefficients(inliers, coefficients, refined);
      model->selectWithinDistance(refined, options.distance_threshold_m, inliers);
    }
    if (inliers.size() < static_cast<std::size_t>(options.min_points)) break;

    // Connected pieces of the inliers, largest first (ties by first index).
    pcl::PointCloud<pcl::PointXYZ>::Ptr inlier_cloud(new pcl::PointCloud<pcl::PointXYZ>);
    inlier_cloud->resize(inliers.size());
    for (std::size_t k = 0; k < inliers.size(); ++k) (*inlier_cloud)[k] = (*cloud)[inliers[k]];
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(inlier_cloud);
    std::vector<pcl::PointIndices> pieces;
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> clustering;
    clustering.setClusterTolerance(options.cluster_tolerance_m);
    clustering.setMinClusterSize(options.min_points);
    clustering.setMaxClusterSize(std::numeric_limits<int>::max());
    clustering.setSearchMethod(tree);
    clustering.setInputCloud(inlier_cloud);
    clustering.extract(pieces);
    for (auto& piece : pieces) std::sort(piece.indices.begin(), piece.indices.end());
    std::sort(pieces.begin(), pieces.end(),
              [](const pcl::PointIndices& a, const pcl::PointIndices& b) {
                return a.indices.size() != b.indices.size() ? a.indices.size() > b.indices.size()
                                                            : a.indices.front() < b.indices.front();
              });
    for (const auto& piece : pieces) {
      if (static_cast<int>(result.planes.size()) >= options.max_planes) break;
      std::vector<std::uint32_t> indices;
      indices.reserve(piece.indices.size());
      for (int k : piece.indices) indices.push_back(remaining[inliers[k]]);
      std::sort(indices.begin(), indices.end());
      DetectedPlane plane;
      FitPlane(points, indices, &plane);
      if (plane.extent_minor_m < options.min_extent_m || plane.rms_m > options.max_rms_m) continue;
      plane.line_id = line_id;
      plane.plane_index = static_cast<int>(result.planes.size());
      result.points_in_planes += plane.point_indices.size();
      result.planes.push_back(std::move(plane));
    }
    // Every inlier of the model leaves the pool (unclustered stragglers too).
    std::vector<char> used(remaining.size(), 0);
    for (int k : inliers) used[k] = 1;
    std::vector<std::uint32_t> next;
    next.reserve(remaining.size() - inliers.size());
    for (std::size_t k = 0; k < remaining.size(); ++k) {
      if (!used[k]) next.push_back(remaining[k]);
    }
    remaining.swap(next);
    failed_in_a_row = result.planes.size() > planes_before ? 0 : failed_in_a_row + 1;
  }
  return result;
}

}  // namespace boresight::bench
