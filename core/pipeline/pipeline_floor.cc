// The flight's information floor from its clouds: every point on an associated plane, grouped
// by the INS record it was posed from.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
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
  // The points by record, each record's in their order in `points`: a counting sort over the
  // cloud's span of records (a sort of (record, position) pairs had been about a sixth of the
  // floor's CPU time).
  std::vector<std::size_t> record_of(points.size());
  std::size_t first_record = std::numeric_limits<std::size_t>::max(), last_record = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    record_of[k] = NearestRecord(trajectory, cloud.PoseTimeOf(cloud.points[points[k].first]));
    first_record = std::min(first_record, record_of[k]);
    last_record = std::max(last_record, record_of[k]);
  }
  std::vector<std::size_t> begin_of(last_record - first_record + 2, 0);  // per record
  for (const std::size_t r : record_of) ++begin_of[r - first_record + 1];
  std::partial_sum(begin_of.begin(), begin_of.end(), begin_of.begin());
  std::vector<std::uint32_t> by_record(points.size());
  {
    std::vector<std::size_t> next(begin_of.begin(), begin_of.end() - 1);
    for (std::size_t k = 0; k < points.size(); ++k) {
      by_record[next[record_of[k] - first_record]++] = static_cast<std::uint32_t>(k);
    }
  }
  std::vector<SolverPoint> record;
  for (std::size_t r = 0; r + 1 < begin_of.size(); ++r) {
    if (begin_of[r] == begin_of[r + 1]) continue;
    for (std::size_t place = begin_of[r]; place < begin_of[r + 1]; ++place) {
      const auto& [index, group] = points[by_record[place]];
      record.push_back(detail::ToSolverPoint(cloud, cloud.points[index], group, cloud.line.id));
    }
    floor->AddRecord(record);
    record.clear();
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
  constexpr std::size_t kFloorsAtOnce = 16;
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
  auto cloud_at = [&](std::size_t k) -> const LineCloud& {
    return k < line_count ? clouds[k] : turn_clouds[k - line_count];
  };
  ThreadPool pool(threads);
  for (std::size_t first = 0; first < cloud_count; first += kFloorsAtOnce) {
    std::vector<InformationFloor> part(std::min(kFloorsAtOnce, cloud_count - first), empty);
    // The largest clouds first, so that the last to finish is a small one (the lines had
    // ended the stage on one core); merged in index order all the same.
    std::vector<std::size_t> largest_first(part.size());
    std::iota(largest_first.begin(), largest_first.end(), first);
    std::stable_sort(largest_first.begin(), largest_first.end(), [&](std::size_t a, std::size_t b) {
      return cloud_at(a).points.size() > cloud_at(b).points.size();
    });
    pool.ForEach(part.size(), [&](std::size_t task, std::size_t) {
      const std::size_t k = largest_first[task];
      const std::size_t j = k - first;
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
