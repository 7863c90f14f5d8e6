#pragma once
// Ray casting against a Scene through a bounding volume hierarchy (binned SAH build,
// iterative traversal). Thread-safe for concurrent Cast() calls once built.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/sim/scene.h"

namespace boresight {

struct RayHit {
  double range_m = 0.0;        // distance along the unit direction, m
  int triangle = -1;           // index into the Scene
  double cos_incidence = 1.0;  // |cos| of the angle between the ray and the surface normal
};

class RayCaster {
 public:
  // Keeps a copy of the triangles it needs; `scene` may go away afterwards.
  explicit RayCaster(const Scene& scene);

  // Nearest hit with range in (min_range_m, max_range_m]; `direction` must be unit length.
  bool Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double min_range_m,
            double max_range_m, RayHit* hit) const;

  int node_count() const { return static_cast<int>(nodes_.size()); }
  int triangle_count() const { return static_cast<int>(tris_.size()); }

 private:
  struct Node {
    float lo[3], hi[3];          // bounds (padded outward)
    std::int32_t left_or_first;  // inner: index of the left child (right = left + 1); leaf: first
    std::int32_t count;          // leaf: number of triangles; inner: 0
  };
  struct Tri {
    Eigen::Vector3d v0, e1, e2;  // Moller-Trumbore form
    Eigen::Vector3d unit_normal;
    std::int32_t scene_index;
  };
  void Build(const Scene& scene);

  std::vector<Node> nodes_;
  std::vector<Tri> tris_;
};

}  // namespace boresight
