#include "core/sim/ray_caster.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/util/error.h"

namespace boresight {
namespace {

struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  void Grow(const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void Grow(const Box& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  double Area() const {
    if (lo.x() > hi.x()) return 0.0;
    const Eigen::Vector3d d = hi - lo;
    return 2.0 * (d.x() * d.y() + d.y() * d.z() + d.z() * d.x());
  }
};

constexpr int kBins = 12;
constexpr int kMaxLeafSize = 4;
constexpr int kMaxDepth = 120;  // traversal stack below holds 2 entries per level

struct BuildItem {
  Box box;
  Eigen::Vector3d centroid;
  int index;
};

}  // namespace

RayCaster::RayCaster(const Scene& scene) { Build(scene); }

void RayCaster::Build(const Scene& scene) {
  const int n = scene.size();
  std::vector<BuildItem> items(n);
  for (int i = 0; i < n; ++i) {
    const SceneTriangle& t = scene.triangle(i);
    items[i].box.Grow(t.a);
    items[i].box.Grow(t.b);
    items[i].box.Grow(t.c);
    items[i].centroid = (t.a + t.b + t.c) / 3.0;
    items[i].index = i;
  }
  nodes_.clear();
  nodes_.reserve(2 * std::max(n, 1));
  struct Task {
    int node, begin, end, depth;
  };
  std::vector<Task> stack;
  nodes_.push_back(Node{});
  stack.push_back(Task{0, 0, n, 0});
  auto set_bounds = [this](int node, const Box& box) {
    for (int k = 0; k < 3; ++k) {
      // Pad so that the float bounds contain the double geometry.
      const double pad = 1e-4 + 1e-6 * std::max(std::abs(box.lo[k]), std::abs(box.hi[k]));
      nodes_[node].lo[k] = static_cast<float>(box.lo[k] - pad);
      nodes_[node].hi[k] = static_cast<float>(box.hi[k] + pad);
    }
  };
  while (!stack.empty()) {
    const Task task = stack.back();
    stack.pop_back();
    Box bounds, centroid_bounds;
    for (int i = task.begin; i < task.end; ++i) {
      bounds.Grow(items[i].box);
      centroid_bounds.Grow(items[i].centroid);
    }
    set_bounds(task.node, bounds);
    const int count = task.end - task.begin;
    int split = -1;
    if (count > kMaxLeafSize) {
      // Binned SAH over the widest centroid axis.
      const Eigen::Vector3d extent = centroid_bounds.hi - centroid_bounds.lo;
      int axis = 0;
      if (extent.y() > extent[axis]) axis = 1;
      if (extent.z() > extent[axis]) axis = 2;
      if (extent[axis] > 1e-12) {
        Box bin_box[kBins];
        int bin_count[kBins] = {};
        const double scale = kBins / extent[axis];
        auto bin_of = [&](const BuildItem& item) {
          return std::min(kBins - 1, static_cast<int>(
                                         (item.centroid[axis] - centroid_bounds.lo[axis]) * scale));
        };
        for (int i = task.begin; i < task.end; ++i) {
          const int b = bin_of(items[i]);
          ++bin_count[b];
          bin_box[b].Grow(items[i].box);
        }
        double left_area[kBins], right_area[kBins];
        int left_count[kBins], right_count[kBins];
        Box acc;
        int c = 0;
        for (int b = 0; b < kBins; ++b) {
          acc.Grow(bin_box[b]);
          c += bin_count[b];
          left_area[b] = acc.Area();
          left_count[b] = c;
        }
        acc = Box();
        c = 0;
        for (int b = kBins - 1; b >= 0; --b) {
          acc.Grow(bin_box[b]);
          c += bin_count[b];
          right_area[b] = acc.Area();
          right_count[b] = c;
        }
        double best_cost = count * bounds.Area();  // cost of a leaf
        int best_bin = -1;
        for (int b = 0; b + 1 < kBins; ++b) {
          if (left_count[b] == 0 || right_count[b + 1] == 0) continue;
          const double cost = 0.5 * bounds.Area() + left_area[b] * left_count[b] +
                              right_area[b + 1] * right_count[b + 1];
          if (cost < best_cost) {
            best_cost = cost;
            best_bin = b;
          }
        }
        if (best_bin >= 0) {
          auto mid =
              std::partition(items.begin() + task.begin, items.begin() + task.end,
                             [&](const BuildItem& item) { return bin_of(item) <= best_bin; });
          split = static_cast<int>(mid - items.begin());
        } else if (count > 64) {
          // Many triangles with coincident centroids: split by median to bound leaf size.
          split = task.begin + count / 2;
          std::nth_element(items.begin() + task.begin, items.begin() + split,
                           items.begin() + task.end,
                           [axis](const BuildItem& a, const BuildItem& b) {
                             return a.centroid[axis] < b.centroid[axis];
                           });
        }
      }
    }
    if (split <= task.begin || split >= task.end) {
      nodes_[task.node].left_or_first = task.begin;
      nodes_[task.node].count = count;
      continue;
    }
    const int left = static_cast<int>(nodes_.size());
    nodes_.push_back(Node{});
    nodes_.push_back(Node{});
    nodes_[task.node].left_or_first = left;
    nodes_[task.node].count = 0;
    if (task.depth + 1 >= kMaxDepth) throw Error("ray caster: scene too deep for the BVH");
    stack.push_back(Task{left + 1, split, task.end, task.depth + 1});
    stack.push_back(Task{left, task.begin, split, task.depth + 1});
  }
  tris_.resize(n);
  for (int i = 0; i < n; ++i) {
    const SceneTriangle& t = scene.triangle(items[i].index);
    tris_[i].v0 = t.a;
    tris_[i].e1 = t.b - t.a;
    tris_[i].e2 = t.c - t.a;
    tris_[i].unit_normal = tris_[i].e1.cross(tris_[i].e2).normalized();
    tris_[i].scene_index = items[i].index;
  }
}

bool RayCaster::Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                     double min_range_m, double max_range_m, RayHit* hit) const {
  if (nodes_.empty() || tris_.empty()) return false;
  const float ox = static_cast<float>(origin.x()), oy = static_cast<float>(origin.y()),
              oz = static_cast<float>(origin.z());
  auto inv = [](double d) {
    return static_cast<float>(std::abs(d) > 1e-30 ? 1.0 / d : std::copysign(1e30, d));
  };
  const float ix = inv(direction.x()), iy = inv(direction.y()), iz = inv(direction.z());
  double best = max_range_m;
  int best_tri = -1;
  // Slab test; returns the entry distance or +inf when missed.
  auto enter = [&](const Node& node) {
    float t0x = (node.lo[0] - ox) * ix, t1x = (node.hi[0] - ox) * ix;
    float t0y = (node.lo[1] - oy) * iy, t1y = (node.hi[1] - oy) * iy;
    float t0z = (node.lo[2] - oz) * iz, t1z = (node.hi[2] - oz) * iz;
    const float tmin = std::max({std::min(t0x, t1x), std::min(t0y, t1y), std::min(t0z, t1z), 0.0f});
    const float tmax = std::min({std::max(t0x, t1x), std::max(t0y, t1y), std::max(t0z, t1z),
                                 static_cast<float>(best) * 1.0001f + 1e-3f});
    return tmin <= tmax ? tmin : std::numeric_limits<float>::infinity();
  };
  int stack[2 * kMaxDepth + 2];
  int top = 0;
  if (enter(nodes_[0]) == std::numeric_limits<float>::infinity()) return false;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (node.count > 0) {
      for (int i = node.left_or_first; i < node.left_or_first + node.count; ++i) {
        const Tri& t = tris_[i];
        const Eigen::Vector3d p = direction.cross(t.e2);
        const double det = t.e1.dot(p);
        if (std::abs(det) < 1e-14) continue;
        const double inv_det = 1.0 / det;
        const Eigen::Vector3d s = origin - t.v0;
        const double u = s.dot(p) * inv_det;
        if (u < 0.0 || u > 1.0) continue;
        const Eigen::Vector3d q = s.cross(t.e1);
        const double v = direction.dot(q) * inv_det;
        if (v < 0.0 || u + v > 1.0) continue;
        const double range = t.e2.dot(q) * inv_det;
        if (range > min_range_m && range < best) {
          best = range;
          best_tri = i;
        }
      }
      continue;
    }
    const int left = node.left_or_first;
    const float dl = enter(nodes_[left]);
    const float dr = enter(nodes_[left + 1]);
    const float inf = std::numeric_limits<float>::infinity();
    // Push the far child first so the near one is visited first.
    if (dl < dr) {
      if (dr != inf) stack[top++] = left + 1;
      if (dl != inf) stack[top++] = left;
    } else {
      if (dl != inf) stack[top++] = left;
      if (dr != inf) stack[top++] = left + 1;
    }
  }
  if (best_tri < 0) return false;
  hit->range_m = best;
  hit->triangle = tris_[best_tri].scene_index;
  hit->cos_incidence = std::abs(tris_[best_tri].unit_normal.dot(direction));
  return true;
}

}  // namespace boresight
