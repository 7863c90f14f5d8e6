#include "ui/model/plane_matching.h"

#include <algorithm>
#include <cmath>

#include "core/planes/plane_association.h"

namespace boresight::ui {

int MatchPlane(const PlaneFootprint& footprint, const LineCloud& cloud,
               const Extrinsics& extrinsics, const std::vector<DetectedPlane>& candidates,
               const PlaneMatchOptions& options) {
  const std::vector<std::uint32_t>& indices = footprint.plane.point_indices;
  if (indices.empty()) return -1;
  // The footprint's points where the candidates' detection put them.
  const Rigid3d body_from_lidar = extrinsics.ToBodyFromLidar();
  const std::size_t step =
      std::max<std::size_t>(1, indices.size() / std::max<std::size_t>(1, options.max_points));
  std::vector<Eigen::Vector3d> points_in_local_m;
  for (std::size_t k = 0; k < indices.size(); k += step) {
    if (indices[k] >= cloud.points.size()) continue;
    points_in_local_m.push_back(GeoreferencePoint(cloud.points[indices[k]], body_from_lidar));
  }
  if (points_in_local_m.empty()) return -1;

  int best = -1;
  std::size_t best_covered = 0;
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(options.bounds_margin_m);
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const DetectedPlane& candidate = candidates[c];
    if (candidate.line_id != footprint.flight_line) continue;
    if (NormalAngleDeg(candidate, footprint.plane) > options.max_normal_angle_deg) continue;
    const Eigen::Vector3d low = candidate.min_in_local_m - margin;
    const Eigen::Vector3d high = candidate.max_in_local_m + margin;
    std::size_t covered = 0;
    for (const Eigen::Vector3d& x : points_in_local_m) {
      if (std::abs(candidate.SignedDistance(x)) > options.max_distance_m) continue;
      if ((x.array() < low.array()).any() || (x.array() > high.array()).any()) continue;
      ++covered;
    }
    if (covered > best_covered) {
      best_covered = covered;
      best = static_cast<int>(c);
    }
  }
  if (best_covered < options.min_covered_fraction * points_in_local_m.size()) return -1;
  return best;
}

}  // namespace boresight::ui
