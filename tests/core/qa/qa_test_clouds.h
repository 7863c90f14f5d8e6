#pragma once
// Hand-made line clouds for the QA tests: each point given in the local frame and a fixed
// body pose, so that georeferencing with identity extrinsics gives the point back.

#include <Eigen/Geometry>
#include <vector>

#include "core/segmentation/line_cloud.h"

namespace boresight::testing {

// A cloud of line `id` whose body pose is `local_from_body` for every point; the points are
// given in the local frame as they come out with identity extrinsics.
inline LineCloud MakeCloud(
    int id, const std::vector<Eigen::Vector3d>& points_in_local_m,
    const Eigen::Matrix3d& local_from_body_rotation = Eigen::Matrix3d::Identity()) {
  LineCloud cloud;
  cloud.line.id = id;
  const Eigen::Quaterniond q(local_from_body_rotation);
  for (const Eigen::Vector3d& p : points_in_local_m) {
    PosedPoint posed;
    posed.local_from_body_rotation = q;
    posed.point_in_lidar_m = (local_from_body_rotation.transpose() * p).cast<float>();
    cloud.points.push_back(posed);
  }
  return cloud;
}

}  // namespace boresight::testing
