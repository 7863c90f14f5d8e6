#include "core/pipeline/manual_decisions.h"

#include <algorithm>
#include <cmath>

namespace boresight {

namespace {

void DropSmallGroups(ManualAssociations* manual) {
  manual->groups.erase(std::remove_if(manual->groups.begin(), manual->groups.end(),
                                      [](const auto& g) { return g.size() < 2; }),
                       manual->groups.end());
}

bool Contains(const std::vector<PlaneRef>& refs, const PlaneRef& r) {
  return std::find(refs.begin(), refs.end(), r) != refs.end();
}

}  // namespace

void AddPlaneToGroup(ManualAssociations* manual, const PlaneRef& plane,
                     const std::vector<PlaneRef>& group_members) {
  // Leave any manual group it was in, and any exclusion.
  for (auto& g : manual->groups) g.erase(std::remove(g.begin(), g.end(), plane), g.end());
  manual->excluded.erase(std::remove(manual->excluded.begin(), manual->excluded.end(), plane),
                         manual->excluded.end());
  std::vector<PlaneRef> members = group_members;
  members.push_back(plane);
  std::sort(members.begin(), members.end());
  members.erase(std::unique(members.begin(), members.end()), members.end());
  // Fold the members' old manual groups into the new one.
  std::vector<std::vector<PlaneRef>> kept;
  for (auto& g : manual->groups) {
    const bool overlaps =
        std::any_of(g.begin(), g.end(), [&](const PlaneRef& r) { return Contains(members, r); });
    if (!overlaps && !g.empty()) kept.push_back(g);
  }
  kept.push_back(members);
  manual->groups = kept;
  DropSmallGroups(manual);
}

void GroupPlanes(ManualAssociations* manual, std::vector<PlaneRef> planes) {
  std::sort(planes.begin(), planes.end());
  planes.erase(std::unique(planes.begin(), planes.end()), planes.end());
  if (planes.size() < 2) return;
  for (auto& g : manual->groups) {
    g.erase(std::remove_if(g.begin(), g.end(),
                           [&](const PlaneRef& r) {
                             return std::binary_search(planes.begin(), planes.end(), r);
                           }),
            g.end());
  }
  DropSmallGroups(manual);
  manual->groups.push_back(planes);
}

void SplitPlanes(ManualAssociations* manual, std::vector<PlaneRef> members) {
  // Remove manual groups holding these planes, and keep them apart from now on.
  manual->groups.erase(
      std::remove_if(manual->groups.begin(), manual->groups.end(),
                     [&](const std::vector<PlaneRef>& g) {
                       return std::any_of(g.begin(), g.end(),
                                          [&](const PlaneRef& r) { return Contains(members, r); });
                     }),
      manual->groups.end());
  std::sort(members.begin(), members.end());
  manual->splits.push_back(members);
}

void ExcludePlane(ManualAssociations* manual, const PlaneRef& plane) {
  for (auto& g : manual->groups) g.erase(std::remove(g.begin(), g.end(), plane), g.end());
  DropSmallGroups(manual);
  if (!Contains(manual->excluded, plane)) manual->excluded.push_back(plane);
}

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

}  // namespace boresight
