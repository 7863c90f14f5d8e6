// The flight's information floor from its clouds: every point on an associated plane, grouped
// by the INS record it was posed from.
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "core/pipeline/pipeline_internal.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace boresight {

namespace {

// The index of the trajectory record nearest `time_s`.
std::size_t NearestRecord(const Trajectory& trajectory, double time_s) {
  const std::vector<NavRecord>& records = trajectory.records();
  auto it = std::lower_bound(records.begin(), records.end(), time_s,
                             [](const NavRecord& r, double t) { return r.time_gps_sow < t; });
  if (it == records.end()) return records.size() - 1;
  const std::size_t i = static_cast<std::size_t>(it - records.begin());
  if (i > 0 && time_s - records[i - 1].time_gps_sow < it->time_gps_sow - time_s) return i - 1;
  return i;
}

// Feeds one cloud's points (index, group) to the floor, record by record.
void AddCloud(const LineCloud& cloud, std::vector<std::pair<std::uint32_t, int>> points,
              InformationFloor* floor) {
  if (points.empty()) return;
  const Trajectory& trajectory = *cloud.trajectory;
  std::vector<std::pair<std::size_t, std::size_t>> order;  // (record, position in points)
  order.reserve(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    order.emplace_back(NearestRecord(trajectory, cloud.PoseTimeOf(cloud.points[points[k].first])),
                       k);
  }
  std::sort(order.begin(), order.end());
  std::vector<SolverPoint> record;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto& [index, group] = points[order[k].second];
    record.push_back(detail::ToSolverPoint(cloud, cloud.points[index], group, cloud.line.id));
    if (k + 1 == order.size() || order[k + 1].first != order[k].first) {
      floor->AddRecord(record);
      record.clear();
    }
  }
}

}  // namespace

FloorNoise WithSlowInsError(FloorNoise noise, const SolverOptions& solver) {
  if (!solver.trajectory_correction) return noise;
  noise.slow_position_sigma_m = solver.trajectory_sigma_m;
  noise.slow_roll_pitch_sigma_deg = solver.ins_sigma_roll_pitch_deg;
  noise.slow_heading_sigma_deg = solver.ins_sigma_heading_deg;
  noise.slow_correlation_time_s = solver.trajectory_correlation_time_s;
  return noise;
}

RecordNoise RecordNoiseOf(const FloorNoise& noise, const SolverOptions& solver,
                          const Trajectory* trajectory) {
  RecordNoise out;
  if (!solver.record_noise_weighting || trajectory == nullptr || trajectory->size() < 2) return out;
  out.record_spacing_s = trajectory->duration_s() / static_cast<double>(trajectory->size() - 1);
  out.range_sigma_m = noise.range_sigma_m;
  out.horizontal_m = noise.ins_sigma_horizontal_m;
  out.vertical_m = noise.ins_sigma_vertical_m;
  out.roll_pitch_deg = noise.ins_sigma_roll_pitch_deg;
  out.heading_deg = noise.ins_sigma_heading_deg;
  return out;
}

InformationFloorEstimate EstimateInformationFloor(
    const std::vector<LineCloud>& clouds, const std::vector<LineCloud>& turn_clouds,
    const std::vector<DetectedPlane>& detected, const AssociationResult& association,
    const std::vector<int>& flight_line_of, const SolverInput& input,
    const std::vector<Eigen::Vector4d>& planes, const Extrinsics& extrinsics,
    const std::array<bool, kSolverParameterCount>& fixed, double turn_gate_m,
    const FloorNoise& noise, int threads) {
  InformationFloorEstimate estimate;
  estimate.noise = noise;
  if (clouds.empty() || clouds.front().trajectory == nullptr || planes.empty()) return estimate;
  Require(planes.size() == association.groups.size(),
          "information floor: one solved plane per group is needed");
  const std::vector<Eigen::AlignedBox3d> boxes =
      detail::GroupBoxes(input.points, planes.size(), extrinsics);
  std::vector<Eigen::Vector3d> centres;
  for (std::size_t g = 0; g < planes.size(); ++g) {
    const Eigen::Vector3d c = boxes[g].isEmpty() ? Eigen::Vector3d(Eigen::Vector3d::Zero())
                                                 : Eigen::Vector3d(boxes[g].center());
    const Eigen::Vector3d n = planes[g].head<3>();
    centres.push_back(c - n * (n.dot(c) - planes[g](3)));
  }
  const double time_offset_s = clouds.front().time_offset_correction_s;
  // The slow error's knots span the lines and the turns.
  double begin_s = std::numeric_limits<double>::infinity();
  double end_s = -std::numeric_limits<double>::infinity();
  for (const auto* list : {&clouds, &turn_clouds}) {
    for (const LineCloud& c : *list) {
      begin_s = std::min(begin_s, c.line.begin_time_gps_sow);
      end_s = std::max(end_s, c.line.end_time_gps_sow);
    }
  }
  InformationFloor floor(planes, centres, extrinsics, time_offset_s, fixed, noise, begin_s, end_s);
  // One floor per cloud (the lines, then the turns), each filled on any thread and merged in
  // that order: the same bits whatever the thread count. A few at a time, as each holds the
  // information of the slow error's knots.
  const std::size_t line_count = clouds.size();
  const std::size_t cloud_count = line_count + turn_clouds.size();
  const InformationFloor empty = floor;
  constexpr std::size_t kFloorsAtOnce = 8;
  const auto index = detail::PlaneIndex(detected);
  // The lines: each associated plane's inliers, in its flight line's cloud.
  auto add_line = [&](const LineCloud& cloud, InformationFloor* out) {
    if (cloud.trajectory == nullptr) return;
    std::vector<std::pair<std::uint32_t, int>> points;
    for (std::size_t g = 0; g < association.groups.size(); ++g) {
      for (const PlaneRef& r : association.groups[g].members) {
        const int line = flight_line_of.empty() ? r.line_id : flight_line_of.at(r.line_id);
        if (line != cloud.line.id) continue;
        auto it = index.find(r);
        if (it == index.end()) continue;
        for (std::uint32_t i : it->second->point_indices)
          points.emplace_back(i, static_cast<int>(g));
      }
    }
    AddCloud(cloud, std::move(points), out);
  };
  // The turns: their points on the groups' planes.
  auto add_turn = [&](const LineCloud& turn, InformationFloor* out) {
    if (turn.trajectory == nullptr) return;
    // One thread: the floor's clouds are already spread over the threads.
    const auto on_plane =
        detail::PointsOnGroups(turn, boxes, planes, extrinsics, turn_gate_m, /*threads=*/1);
    std::vector<std::pair<std::uint32_t, int>> points;
    for (std::size_t g = 0; g < on_plane.size(); ++g) {
      for (std::uint32_t i : on_plane[g]) points.emplace_back(i, static_cast<int>(g));
    }
    AddCloud(turn, std::move(points), out);
  };
  ThreadPool pool(threads);
  for (std::size_t first = 0; first < cloud_count; first += kFloorsAtOnce) {
    std::vector<InformationFloor> part(std::min(kFloorsAtOnce, cloud_count - first), empty);
    pool.ForEach(part.size(), [&](std::size_t j, std::size_t) {
      const std::size_t k = first + j;
      if (k < line_count) {
        add_line(clouds[k], &part[j]);
      } else {
        add_turn(turn_clouds[k - line_count], &part[j]);
      }
    });
    for (const InformationFloor& p : part) floor.Merge(p);
  }
  estimate.computed = true;
  estimate.sigma = floor.Sigma();
  estimate.points = floor.point_count();
  estimate.records = floor.record_count();
  return estimate;
}

}  // namespace boresight
