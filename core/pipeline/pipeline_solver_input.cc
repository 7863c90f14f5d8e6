// The solver's input from the associated planes: their points (and the turns' on them) with
// poses and motion, and the initial plane parameters.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "core/pipeline/pipeline_internal.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace boresight {

using detail::CloudOfLine;
using detail::PlaneIndex;

namespace {

// At most `max_points` (0 = all) of `indices`, evenly spread.
std::vector<std::uint32_t> EvenlySpread(const std::vector<std::uint32_t>& indices, int max_points) {
  const std::size_t limit = max_points > 0 ? static_cast<std::size_t>(max_points) : indices.size();
  const double step = indices.size() > limit ? static_cast<double>(indices.size()) / limit : 1.0;
  std::vector<std::uint32_t> out;
  for (double k = 0; static_cast<std::size_t>(k) < indices.size(); k += step) {
    out.push_back(indices[static_cast<std::size_t>(k)]);
  }
  return out;
}

// The plane's points (in their order) that are the first in their cell of a grid of
// `spacing_m` (local frame, from the plane's centroid), georeferenced with `body_from_lidar`.
// Sorted by cell rather than hashed: a plane holds up to millions of points.
std::vector<std::uint32_t> FirstPointPerCell(const LineCloud& cloud, const DetectedPlane& plane,
                                             const Rigid3d& body_from_lidar, double spacing_m) {
  const double inv = 1.0 / spacing_m;
  auto axis = [&](double v) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv)) + (1 << 20)) &
           0x1FFFFF;
  };
  const std::vector<std::uint32_t>& indices = plane.point_indices;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> cell_of(indices.size());  // cell, rank
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const Eigen::Vector3d p =
        GeoreferencePoint(cloud.points[indices[k]], body_from_lidar) - plane.centroid_in_local_m;
    cell_of[k] = {axis(p.x()) | axis(p.y()) << 21 | axis(p.z()) << 42,
                  static_cast<std::uint32_t>(k)};
  }
  std::sort(cell_of.begin(), cell_of.end());
  std::vector<std::uint32_t> first_ranks;
  for (std::size_t k = 0; k < cell_of.size(); ++k) {
    if (k == 0 || cell_of[k].first != cell_of[k - 1].first)
      first_ranks.push_back(cell_of[k].second);
  }
  std::sort(first_ranks.begin(), first_ranks.end());
  std::vector<std::uint32_t> chosen(first_ranks.size());
  for (std::size_t k = 0; k < first_ranks.size(); ++k) chosen[k] = indices[first_ranks[k]];
  return chosen;
}

}  // namespace

namespace detail {

SolverPoint ToSolverPoint(const LineCloud& cloud, const PosedPoint& p, int group, int line) {
  SolverPoint sp;
  sp.point_in_lidar_m = p.point_in_lidar_m.cast<double>();
  sp.local_from_body_rotation = p.local_from_body_rotation.toRotationMatrix();
  sp.local_from_body_translation_m = p.local_from_body_translation_m;
  sp.group = group;
  sp.line_id = line;
  sp.time_s = cloud.line.begin_time_gps_sow + p.time_since_line_start_s;
  if (cloud.trajectory != nullptr) {
    const double t = std::clamp(cloud.PoseTimeOf(p), cloud.trajectory->start_time(),
                                cloud.trajectory->end_time());
    const Trajectory::Motion motion = cloud.trajectory->MotionAt(t);
    sp.velocity_local_mps = motion.velocity_local_mps;
    sp.angular_rate_body_radps = motion.angular_rate_body_radps;
    sp.posed_time_offset_s = cloud.time_offset_correction_s;
  }
  return sp;
}

std::vector<Eigen::AlignedBox3d> GroupBoxes(const std::vector<SolverPoint>& points,
                                            std::size_t group_count, const Extrinsics& extrinsics) {
  const Rigid3d body_from_lidar = extrinsics.ToBodyFromLidar();
  std::vector<Eigen::AlignedBox3d> box(group_count);
  for (const SolverPoint& p : points) {
    box.at(static_cast<std::size_t>(p.group))
        .extend(p.local_from_body_rotation * (body_from_lidar * p.point_in_lidar_m) +
                p.local_from_body_translation_m);
  }
  for (Eigen::AlignedBox3d& b : box) {
    if (b.isEmpty()) continue;
    b.min().array() -= kTurnPointBoxMarginM;
    b.max().array() += kTurnPointBoxMarginM;
  }
  return box;
}

namespace {

// The groups whose box may contain a point, by a horizontal grid over the boxes: a turn holds
// millions of points and a flight dozens of groups, and most boxes are far from any one point.
// Each cell lists its groups in ascending order, so that a search over them finds the same
// group as one over all of them.
class GroupBoxGrid {
 public:
  explicit GroupBoxGrid(const std::vector<Eigen::AlignedBox3d>& boxes) {
    Eigen::AlignedBox2d all;
    for (const Eigen::AlignedBox3d& b : boxes) {
      if (!b.isEmpty()) all.extend(Eigen::AlignedBox2d(b.min().head<2>(), b.max().head<2>()));
    }
    if (all.isEmpty()) return;
    origin_ = all.min();
    const Eigen::Vector2d size = all.sizes();
    cell_m_ = std::max({size.x() / kMaxCellsPerAxis, size.y() / kMaxCellsPerAxis, kMinCellM});
    inverse_cell_m_ = 1.0 / cell_m_;
    columns_ = static_cast<int>(size.x() / cell_m_) + 1;
    rows_ = static_cast<int>(size.y() / cell_m_) + 1;
    cells_.resize(static_cast<std::size_t>(columns_) * static_cast<std::size_t>(rows_));
    for (std::size_t g = 0; g < boxes.size(); ++g) {
      if (boxes[g].isEmpty()) continue;
      const int c0 = Column(boxes[g].min().x()), c1 = Column(boxes[g].max().x());
      const int r0 = Row(boxes[g].min().y()), r1 = Row(boxes[g].max().y());
      for (int r = r0; r <= r1; ++r) {
        for (int c = c0; c <= c1; ++c) cells_[Cell(c, r)].push_back(static_cast<int>(g));
      }
    }
  }
  // The groups whose box's horizontal extent covers the cell of `x` (none outside the grid).
  // A point's cell and a box's cells come from the same monotonic map (a product with the
  // inverse cell size: a division per axis had been a fifth of the turn points' matching), so
  // every box that contains a point is among its cell's.
  const std::vector<int>& Candidates(const Eigen::Vector3d& x) const {
    if (cells_.empty()) return none_;
    const double cx = std::floor((x.x() - origin_.x()) * inverse_cell_m_);
    const double cy = std::floor((x.y() - origin_.y()) * inverse_cell_m_);
    if (!(cx >= 0 && cx < columns_ && cy >= 0 && cy < rows_)) return none_;
    return cells_[Cell(static_cast<int>(cx), static_cast<int>(cy))];
  }

 private:
  static constexpr double kMaxCellsPerAxis = 256.0;
  static constexpr double kMinCellM = 2.0;
  int Column(double x) const {
    return std::clamp(static_cast<int>(std::floor((x - origin_.x()) * inverse_cell_m_)), 0,
                      columns_ - 1);
  }
  int Row(double y) const {
    return std::clamp(static_cast<int>(std::floor((y - origin_.y()) * inverse_cell_m_)), 0,
                      rows_ - 1);
  }
  std::size_t Cell(int c, int r) const {
    return static_cast<std::size_t>(r) * static_cast<std::size_t>(columns_) +
           static_cast<std::size_t>(c);
  }
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  double cell_m_ = 1.0, inverse_cell_m_ = 1.0;
  int columns_ = 0, rows_ = 0;
  std::vector<std::vector<int>> cells_;
  std::vector<int> none_;
};

}  // namespace

std::vector<std::vector<std::uint32_t>> PointsOnGroups(
    const LineCloud& cloud, const std::vector<Eigen::AlignedBox3d>& boxes,
    const std::vector<Eigen::Vector4d>& planes, const Extrinsics& extrinsics, double max_distance_m,
    int threads, std::vector<std::vector<double>>* distances_m) {
  const Rigid3d body_from_lidar = extrinsics.ToBodyFromLidar();
  const GroupBoxGrid grid(boxes);
  // In chunks of the cloud, each chunk's lists in index order, joined in chunk order: the
  // same lists for any thread count.
  constexpr std::size_t kChunkPoints = 1 << 16;
  const std::size_t n = cloud.points.size();
  const std::size_t chunks = (n + kChunkPoints - 1) / kChunkPoints;
  std::vector<std::vector<std::vector<std::uint32_t>>> per_chunk(
      chunks, std::vector<std::vector<std::uint32_t>>(planes.size()));
  std::vector<std::vector<std::vector<double>>> per_chunk_m(
      distances_m != nullptr ? chunks : 0, std::vector<std::vector<double>>(planes.size()));
  ForEachInParallel(chunks, threads, [&](std::size_t c, std::size_t) {
    std::vector<std::vector<std::uint32_t>>& on_plane = per_chunk[c];
    for (std::size_t i = c * kChunkPoints; i < std::min(n, (c + 1) * kChunkPoints); ++i) {
      const Eigen::Vector3d x = GeoreferencePoint(cloud.points[i], body_from_lidar);
      int best = -1;
      double best_distance = max_distance_m;
      for (const int g : grid.Candidates(x)) {
        const std::size_t k = static_cast<std::size_t>(g);
        if (!boxes[k].contains(x)) continue;
        const double d = std::abs(planes[k].head<3>().dot(x) - planes[k](3));
        if (d < best_distance) {
          best_distance = d;
          best = g;
        }
      }
      if (best < 0) continue;
      on_plane[static_cast<std::size_t>(best)].push_back(static_cast<std::uint32_t>(i));
      if (distances_m != nullptr)
        per_chunk_m[c][static_cast<std::size_t>(best)].push_back(best_distance);
    }
  });
  std::vector<std::vector<std::uint32_t>> on_plane(planes.size());
  for (std::size_t g = 0; g < planes.size(); ++g) {
    std::size_t count = 0;
    for (const auto& chunk : per_chunk) count += chunk[g].size();
    on_plane[g].reserve(count);
    for (const auto& chunk : per_chunk) {
      on_plane[g].insert(on_plane[g].end(), chunk[g].begin(), chunk[g].end());
    }
  }
  if (distances_m != nullptr) {
    distances_m->assign(planes.size(), {});
    for (std::size_t g = 0; g < planes.size(); ++g) {
      (*distances_m)[g].reserve(on_plane[g].size());
      for (const auto& chunk : per_chunk_m)
        (*distances_m)[g].insert((*distances_m)[g].end(), chunk[g].begin(), chunk[g].end());
    }
  }
  return on_plane;
}

TurnMatches TurnMatches::Within(double gate_m) const {
  if (gate_m > max_distance_m) throw Error("turn points matched within a gate cannot widen it");
  TurnMatches out;
  out.max_distance_m = gate_m;
  out.indices.resize(indices.size());
  out.distances_m.resize(indices.size());
  for (std::size_t t = 0; t < indices.size(); ++t) {
    out.indices[t].resize(indices[t].size());
    out.distances_m[t].resize(indices[t].size());
    for (std::size_t g = 0; g < indices[t].size(); ++g) {
      // The nearest plane within the wide gate is the nearest within the narrow one when it
      // is close enough (the comparison PointsOnGroups makes), and none is otherwise.
      for (std::size_t k = 0; k < indices[t][g].size(); ++k) {
        if (!(distances_m[t][g][k] < gate_m)) continue;
        out.indices[t][g].push_back(indices[t][g][k]);
        out.distances_m[t][g].push_back(distances_m[t][g][k]);
      }
    }
  }
  return out;
}

TurnMatches MatchTurnPoints(const std::vector<LineCloud>& turns, const Extrinsics& extrinsics,
                            const SamplingOptions& options, double max_distance_m,
                            const SolverInput& input, int threads) {
  options.Check();
  TurnMatches matches;
  matches.max_distance_m = max_distance_m;
  if (!options.turn_points || turns.empty() || !(max_distance_m > 0)) return matches;
  const std::size_t groups = input.initial_planes.size();
  const std::vector<Eigen::AlignedBox3d> box = detail::GroupBoxes(input.points, groups, extrinsics);
  matches.indices.resize(turns.size());
  matches.distances_m.resize(turns.size());
  for (std::size_t t = 0; t < turns.size(); ++t) {
    matches.indices[t] = detail::PointsOnGroups(turns[t], box, input.initial_planes, extrinsics,
                                                max_distance_m, threads, &matches.distances_m[t]);
  }
  return matches;
}

namespace {

// Adds one turn's matched points to `input`, each group's evenly spread to the cap on any
// thread, joined in group order; returns how many.
std::size_t AddTurn(const LineCloud& turn, const std::vector<std::vector<std::uint32_t>>& on_plane,
                    const SamplingOptions& options, SolverInput* input, int threads) {
  const std::size_t groups = input->initial_planes.size();
  Require(on_plane.size() == groups, "turn points matched for other plane groups");
  std::vector<std::vector<SolverPoint>> per_group(groups);
  ForEachInParallel(groups, threads, [&](std::size_t g, std::size_t) {
    for (std::uint32_t i : EvenlySpread(on_plane[g], options.max_points_per_plane)) {
      per_group[g].push_back(
          detail::ToSolverPoint(turn, turn.points[i], static_cast<int>(g), turn.line.id));
    }
  });
  std::size_t added = 0;
  for (const std::vector<SolverPoint>& points : per_group) {
    input->points.insert(input->points.end(), points.begin(), points.end());
    added += points.size();
  }
  return added;
}

}  // namespace

std::size_t AddMatchedTurnPoints(const std::vector<LineCloud>& turns, const TurnMatches& matches,
                                 const SamplingOptions& options, SolverInput* input, int threads) {
  Require(matches.indices.empty() || matches.indices.size() == turns.size(),
          "turn points matched for other turns");
  std::size_t added = 0;
  for (std::size_t t = 0; t < matches.indices.size(); ++t)
    added += AddTurn(turns[t], matches.indices[t], options, input, threads);
  return added;
}

}  // namespace detail

std::size_t AddTurnPoints(const std::vector<LineCloud>& turns, const Extrinsics& extrinsics,
                          const SamplingOptions& options, double max_distance_m, SolverInput* input,
                          int threads) {
  options.Check();
  if (!options.turn_points || turns.empty() || !(max_distance_m > 0)) return 0;
  // One turn at a time: only its matches are held.
  const std::vector<Eigen::AlignedBox3d> box =
      detail::GroupBoxes(input->points, input->initial_planes.size(), extrinsics);
  std::size_t added = 0;
  for (const LineCloud& turn : turns) {
    added += detail::AddTurn(turn,
                             detail::PointsOnGroups(turn, box, input->initial_planes, extrinsics,
                                                    max_distance_m, threads),
                             options, input, threads);
  }
  return added;
}

SolverInput MakeSolverInput(const std::vector<LineCloud>& clouds,
                            const std::vector<DetectedPlane>& planes,
                            const AssociationResult& association, const Extrinsics& extrinsics,
                            const SamplingOptions& options, const std::vector<int>& flight_line_of,
                            int threads) {
  options.Check();
  auto flight_line = [&](int id) {
    if (flight_line_of.empty()) return id;
    if (id < 0 || id >= static_cast<int>(flight_line_of.size())) {
      throw Error("plane of line " + std::to_string(id) + " has no flight line");
    }
    return flight_line_of[static_cast<std::size_t>(id)];
  };
  const auto index = PlaneIndex(planes);
  const Rigid3d body_from_lidar = extrinsics.ToBodyFromLidar();
  // Each group on its own (any thread), joined in group order: the same input for any count.
  struct GroupInput {
    std::vector<SolverPoint> points;
    Eigen::Vector4d plane = Eigen::Vector4d::Zero();
  };
  std::vector<GroupInput> per_group(association.groups.size());
  ForEachInParallel(per_group.size(), threads, [&](std::size_t group, std::size_t) {
    GroupInput& out = per_group[group];
    std::vector<Eigen::Vector3d> x;
    for (const PlaneRef& r : association.groups[group].members) {
      auto it = index.find(r);
      if (it == index.end()) throw Error("association names a plane that was not detected");
      const DetectedPlane& plane = *it->second;
      const int line = flight_line(r.line_id);
      const LineCloud& cloud = CloudOfLine(clouds, line);
      const std::vector<std::uint32_t> chosen =
          options.min_point_spacing_m > 0
              ? FirstPointPerCell(cloud, plane, body_from_lidar, options.min_point_spacing_m)
              : plane.point_indices;
      for (std::uint32_t i : EvenlySpread(chosen, options.max_points_per_plane)) {
        const PosedPoint& p = cloud.points[i];
        out.points.push_back(detail::ToSolverPoint(cloud, p, static_cast<int>(group), line));
        x.push_back(GeoreferencePoint(p, body_from_lidar));
      }
    }
    std::vector<std::uint32_t> all(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) all[k] = static_cast<std::uint32_t>(k);
    DetectedPlane fit;
    FitPlane(x, all, &fit);
    out.plane = Eigen::Vector4d(fit.normal_in_local.x(), fit.normal_in_local.y(),
                                fit.normal_in_local.z(), fit.offset_m);
  });
  SolverInput input;
  std::size_t count = 0;
  for (const GroupInput& g : per_group) count += g.points.size();
  input.points.reserve(count);
  for (const GroupInput& g : per_group) {
    input.points.insert(input.points.end(), g.points.begin(), g.points.end());
    input.initial_planes.push_back(g.plane);
  }
  return input;
}

SolverResult SolveCalibration(const std::vector<LineCloud>& clouds,
                              const std::vector<DetectedPlane>& planes,
                              const AssociationResult& association, const Extrinsics& initial,
                              const SamplingOptions& sampling, const SolverOptions& options,
                              const SolverIterationCallback& callback,
                              const std::vector<int>& flight_line_of) {
  if (association.groups.empty()) {
    throw Error("no plane was seen in two or more flight lines: nothing to calibrate on");
  }
  const SolverInput input =
      MakeSolverInput(clouds, planes, association, initial, sampling, flight_line_of);
  const double posed = clouds.empty() ? 0.0 : clouds.front().time_offset_correction_s;
  return SolveExtrinsics(input.points, input.initial_planes, initial, options, callback, posed);
}

}  // namespace boresight
