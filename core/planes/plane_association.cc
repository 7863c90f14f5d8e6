#include "core/planes/plane_association.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "core/geometry/pose.h"
#include "core/util/error.h"

namespace boresight {
namespace {

struct UnionFind {
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t Find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  std::vector<std::size_t> parent;
};

bool BoxesOverlap(const DetectedPlane& a, const DetectedPlane& b, double margin) {
  for (int k = 0; k < 3; ++k) {
    if (a.min_in_local_m(k) - margin > b.max_in_local_m(k)) return false;
    if (b.min_in_local_m(k) - margin > a.max_in_local_m(k)) return false;
  }
  return true;
}

std::string RefName(const PlaneRef& r) {
  return "line " + std::to_string(r.line_id) + " plane " + std::to_string(r.plane_index);
}

}  // namespace

void AssociationOptions::Check() const {
  Require(max_normal_angle_deg > 0 && max_normal_angle_deg < 90,
          "association.max_normal_angle_deg must be in (0, 90)");
  Require(max_distance_m > 0, "association.max_distance_m must be > 0");
  Require(extent_margin_m >= 0, "association.extent_margin_m must be >= 0");
  Require(min_lines_per_group >= 2, "association.min_lines_per_group must be >= 2");
}

int PlaneGroup::LineCount() const {
  std::set<int> lines;
  for (const PlaneRef& m : members) lines.insert(m.line_id);
  return static_cast<int>(lines.size());
}

int PlaneGroup::FlightLineCount(const std::vector<int>& flight_line_of) const {
  if (flight_line_of.empty()) return LineCount();
  std::set<int> lines;
  for (const PlaneRef& m : members) {
    lines.insert(flight_line_of.at(static_cast<std::size_t>(m.line_id)));
  }
  return static_cast<int>(lines.size());
}

std::string AssociationResult::BriefReport() const {
  std::ostringstream s;
  s << groups.size() << " plane groups, " << dropped.size() << " planes dropped\n";
  for (const PlaneGroup& g : groups) {
    s << "  group " << g.id << (g.manual ? " (manual)" : "") << ":";
    for (const PlaneRef& m : g.members) s << " " << m.line_id << "/" << m.plane_index;
    s << "\n";
  }
  return s.str();
}

double NormalAngleDeg(const DetectedPlane& a, const DetectedPlane& b) {
  const double c = std::min(1.0, std::abs(a.normal_in_local.dot(b.normal_in_local)));
  return RadToDeg(std::acos(c));
}

double PlaneSeparationM(const DetectedPlane& a, const DetectedPlane& b) {
  return 0.5 * (std::abs(a.SignedDistance(b.centroid_in_local_m)) +
                std::abs(b.SignedDistance(a.centroid_in_local_m)));
}

AssociationResult AssociatePlanes(const std::vector<DetectedPlane>& planes,
                                  const AssociationOptions& options,
                                  const ManualAssociations& manual,
                                  const std::vector<int>& flight_line_of) {
  options.Check();
  for (const DetectedPlane& p : planes) {
    if (!flight_line_of.empty() &&
        (p.line_id < 0 || p.line_id >= static_cast<int>(flight_line_of.size()))) {
      throw Error("plane association: line " + std::to_string(p.line_id) + " has no flight line (" +
                  std::to_string(flight_line_of.size()) + " known)");
    }
  }
  std::map<PlaneRef, std::size_t> index;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    index[{planes[i].line_id, planes[i].plane_index}] = i;
  }
  auto lookup = [&](const PlaneRef& r) {
    auto it = index.find(r);
    if (it == index.end())
      throw Error("manual association names " + RefName(r) + ", which does not exist");
    return it->second;
  };
  std::vector<char> excluded(planes.size(), 0);
  for (const PlaneRef& r : manual.excluded) excluded[lookup(r)] = 1;
  std::set<std::pair<std::size_t, std::size_t>> cannot_link;
  for (const auto& split : manual.splits) {
    for (std::size_t a = 0; a < split.size(); ++a)
      for (std::size_t b = 0; b < split.size(); ++b)
        if (a != b) cannot_link.insert({lookup(split[a]), lookup(split[b])});
  }

  UnionFind uf(planes.size());
  std::vector<char> in_manual(planes.size(), 0);
  for (const auto& group : manual.groups) {
    if (group.empty()) continue;
    const std::size_t first = lookup(group.front());
    for (const PlaneRef& r : group) {
      const std::size_t i = lookup(r);
      if (excluded[i]) continue;
      in_manual[i] = 1;
      uf.parent[uf.Find(i)] = uf.Find(first);
    }
  }
  auto conflicts = [&](std::size_t root_a, std::size_t root_b) {
    for (const auto& [p, q] : cannot_link) {
      if (uf.Find(p) == root_a && uf.Find(q) == root_b) return true;
    }
    return false;
  };

  std::map<int, std::vector<std::size_t>> by_line;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    if (!excluded[i]) by_line[planes[i].line_id].push_back(i);
  }
  auto score = [&](std::size_t i, std::size_t j) {
    const DetectedPlane& a = planes[i];
    const DetectedPlane& b = planes[j];
    const double angle = NormalAngleDeg(a, b);
    if (angle > options.max_normal_angle_deg) return -1.0;
    const double distance = PlaneSeparationM(a, b);
    if (distance > options.max_distance_m) return -1.0;
    if (!BoxesOverlap(a, b, options.extent_margin_m)) return -1.0;
    return angle / options.max_normal_angle_deg + distance / options.max_distance_m;
  };
  for (auto a = by_line.begin(); a != by_line.end(); ++a) {
    for (auto b = std::next(a); b != by_line.end(); ++b) {
      const auto& la = a->second;
      const auto& lb = b->second;
      std::vector<double> s(la.size() * lb.size());
      for (std::size_t x = 0; x < la.size(); ++x)
        for (std::size_t y = 0; y < lb.size(); ++y) s[x * lb.size() + y] = score(la[x], lb[y]);
      for (std::size_t x = 0; x < la.size(); ++x) {
        std::size_t best_y = lb.size();
        for (std::size_t y = 0; y < lb.size(); ++y) {
          const double v = s[x * lb.size() + y];
          if (v >= 0 && (best_y == lb.size() || v < s[x * lb.size() + best_y])) best_y = y;
        }
        if (best_y == lb.size()) continue;
        bool mutual = true;
        for (std::size_t x2 = 0; x2 < la.size(); ++x2) {
          const double v = s[x2 * lb.size() + best_y];
          if (x2 != x && v >= 0 && v < s[x * lb.size() + best_y]) mutual = false;
        }
        if (!mutual) continue;
        const std::size_t i = la[x], j = lb[best_y];
        // Manually grouped planes are not extended automatically.
        if (in_manual[i] || in_manual[j]) continue;
        const std::size_t ri = uf.Find(i), rj = uf.Find(j);
        if (ri == rj || conflicts(ri, rj) || conflicts(rj, ri)) continue;
        // Complete linkage: every member of one set must be compatible with every member of
        // the other, so that chains of near matches do not merge different planes.
        bool compatible = true;
        for (std::size_t u = 0; u < planes.size() && compatible; ++u) {
          if (excluded[u] || uf.Find(u) != ri) continue;
          for (std::size_t v = 0; v < planes.size() && compatible; ++v) {
            if (excluded[v] || uf.Find(v) != rj) continue;
            compatible = NormalAngleDeg(planes[u], planes[v]) <= options.max_normal_angle_deg &&
                         PlaneSeparationM(planes[u], planes[v]) <= options.max_distance_m;
          }
        }
        if (!compatible) continue;
        uf.parent[rj] = ri;
      }
    }
  }

  std::map<std::size_t, std::vector<std::size_t>> sets;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    if (!excluded[i]) sets[uf.Find(i)].push_back(i);
  }
  AssociationResult result;
  std::vector<PlaneGroup> groups;
  for (const auto& [root, members] : sets) {
    PlaneGroup g;
    for (std::size_t i : members) {
      g.members.push_back({planes[i].line_id, planes[i].plane_index});
      g.manual = g.manual || in_manual[i];
    }
    std::sort(g.members.begin(), g.members.end());
    if (g.FlightLineCount(flight_line_of) >= options.min_lines_per_group) {
      groups.push_back(std::move(g));
    } else {
      for (const PlaneRef& r : g.members) result.dropped.push_back(r);
    }
  }
  for (std::size_t i = 0; i < planes.size(); ++i) {
    if (excluded[i]) result.dropped.push_back({planes[i].line_id, planes[i].plane_index});
  }
  std::sort(groups.begin(), groups.end(), [](const PlaneGroup& a, const PlaneGroup& b) {
    return a.members.front() < b.members.front();
  });
  for (std::size_t g = 0; g < groups.size(); ++g) groups[g].id = static_cast<int>(g);
  std::sort(result.dropped.begin(), result.dropped.end());
  result.groups = std::move(groups);
  return result;
}

ManualAssociations TranslateManualAssociations(const ManualAssociations& manual,
                                               const std::vector<DetectedPlane>& previous,
                                               const std::vector<DetectedPlane>& current) {
  std::map<PlaneRef, PlaneRef> mapping;
  for (const DetectedPlane& old_plane : previous) {
    std::size_t best = 0;
    const DetectedPlane* best_plane = nullptr;
    for (const DetectedPlane& new_plane : current) {
      if (new_plane.line_id != old_plane.line_id) continue;
      std::size_t shared = 0;
      auto a = old_plane.point_indices.begin();
      auto b = new_plane.point_indices.begin();
      while (a != old_plane.point_indices.end() && b != new_plane.point_indices.end()) {
        if (*a < *b) {
          ++a;
        } else if (*b < *a) {
          ++b;
        } else {
          ++shared;
          ++a;
          ++b;
        }
      }
      if (shared > best) {
        best = shared;
        best_plane = &new_plane;
      }
    }
    if (best_plane != nullptr && 2 * best > best_plane->point_indices.size()) {
      mapping[{old_plane.line_id, old_plane.plane_index}] = {best_plane->line_id,
                                                             best_plane->plane_index};
    }
  }
  auto translate = [&](const std::vector<PlaneRef>& refs) {
    std::vector<PlaneRef> out;
    for (const PlaneRef& r : refs) {
      auto it = mapping.find(r);
      if (it != mapping.end() && std::find(out.begin(), out.end(), it->second) == out.end()) {
        out.push_back(it->second);
      }
    }
    return out;
  };
  ManualAssociations out;
  for (const auto& g : manual.groups) {
    auto t = translate(g);
    if (!t.empty()) out.groups.push_back(std::move(t));
  }
  out.excluded = translate(manual.excluded);
  for (const auto& s : manual.splits) {
    auto t = translate(s);
    if (t.size() > 1) out.splits.push_back(std::move(t));
  }
  return out;
}

}  // namespace boresight
