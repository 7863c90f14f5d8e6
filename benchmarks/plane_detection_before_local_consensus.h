#pragma once
// The plane detection of the calibration when the speed work began (up to the commit that
// introduced local consensus), kept here as the planes benchmark's baseline: each model drawn
// by PCL's RANSAC from all of the line's remaining (voxel-thinned) points, its inliers split
// into connected pieces by PCL's kd-tree Euclidean clustering, every inlier then leaving the
// pool. Same options, stop rules, refit and filters as that version; RANSAC only.

#include <Eigen/Core>
#include <vector>

#include "core/planes/plane_detection.h"

namespace boresight::bench {

PlaneDetectionResult DetectPlanesBeforeLocalConsensus(
    const std::vector<Eigen::Vector3d>& points_in_local_m, int line_id,
    const PlaneDetectionOptions& options);

}  // namespace boresight::bench
