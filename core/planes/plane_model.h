#pragma once
// The plane model the detection's sample consensus runs on (internal to the planes layer;
// plane_detection.cc uses it): PCL's plane model with an explicit seed, and a faster count of
// the points within a distance and of the points' distances.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/sac_model_plane.h>

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/planes/plane_detection_grids.h"

namespace boresight::detail {

class SeededPlaneModel : public pcl::SampleConsensusModelPlane<pcl::PointXYZ> {
 public:
  // PCL seeds its generator with a constant or the clock; the generator is a protected member.
  SeededPlaneModel(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, std::uint32_t seed)
      : pcl::SampleConsensusModelPlane<pcl::PointXYZ>(cloud, false) {
    rng_alg_.seed(seed);
  }

  // PCL's count (PlaneDistanceAsPcl(...) < threshold): the same count. PCL's own loop copies
  // each point through the stack into a vector, and the copy stalls the load that follows
  // (store forwarding): it had been 4 % of a calibration's CPU samples.
  std::size_t countWithinDistance(const Eigen::VectorXf& coefficients,
                                  const double threshold) const override {
    if (!isModelValid(coefficients)) return 0;
    const Eigen::Vector4f plane = coefficients.head<4>();
    const pcl::PointCloud<pcl::PointXYZ>& cloud = *input_;
    std::size_t count = 0;
    for (const auto index : *indices_) {
      const float distance = PlaneDistanceAsPcl(plane, cloud[static_cast<std::size_t>(index)]);
      count += static_cast<double>(distance) < threshold ? 1 : 0;
    }
    return count;
  }
  // PCL's distances, with the same arithmetic (MSAC, LMedS and MLESAC score a model by them);
  // an invalid model leaves `distances` as it was, as PCL's does.
  void getDistancesToModel(const Eigen::VectorXf& coefficients,
                           std::vector<double>& distances) const override {
    if (!isModelValid(coefficients)) return;
    const Eigen::Vector4f plane = coefficients.head<4>();
    const pcl::PointCloud<pcl::PointXYZ>& cloud = *input_;
    distances.resize(indices_->size());
    for (std::size_t i = 0; i < indices_->size(); ++i)
      distances[i] = PlaneDistanceAsPcl(plane, cloud[static_cast<std::size_t>((*indices_)[i])]);
  }
};

}  // namespace boresight::detail
