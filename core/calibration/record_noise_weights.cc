#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>

#include "core/calibration/solver_problem.h"
#include "core/util/error.h"

namespace boresight::detail {

std::vector<double> RecordNoiseWeights(const std::vector<SolverPoint>& points,
                                       const std::vector<Eigen::Vector4d>& planes,
                                       const Extrinsics& extrinsics, const RecordNoise& noise) {
  std::vector<double> weights(points.size(), 1.0);
  if (!noise.on() || points.empty()) return weights;
  // The points of one (group, line, record slot), by sorting their keys: m per point.
  using Key = std::tuple<int, int, std::int64_t>;
  std::vector<std::pair<Key, std::uint32_t>> keys(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const SolverPoint& p = points[i];
    // The nearest record, for records on multiples of the spacing (as GNSS/INS write them).
    const auto slot = static_cast<std::int64_t>(std::llround(p.time_s / noise.record_spacing_s));
    keys[i] = {Key{p.group, p.line_id, slot}, static_cast<std::uint32_t>(i)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint32_t> shared(points.size(), 1);
  for (std::size_t a = 0; a < keys.size();) {
    std::size_t b = a;
    while (b < keys.size() && keys[b].first == keys[a].first) ++b;
    for (std::size_t k = a; k < b; ++k) shared[keys[k].second] = static_cast<std::uint32_t>(b - a);
    a = b;
  }
  // The record's error along the normal at each point: its position error, and its rotation
  // phi about the local axes moving the point by phi x (x - t).
  const Rigid3d body_from_lidar = extrinsics.ToBodyFromLidar();
  const Eigen::Vector3d position_var(noise.horizontal_m * noise.horizontal_m,
                                     noise.horizontal_m * noise.horizontal_m,
                                     noise.vertical_m * noise.vertical_m);
  const double rp = DegToRad(noise.roll_pitch_deg), h = DegToRad(noise.heading_deg);
  const Eigen::Vector3d rotation_var(rp * rp, rp * rp, h * h);
  const double r2 = noise.range_sigma_m * noise.range_sigma_m;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double m = shared[i];
    if (m <= 1) continue;
    const SolverPoint& p = points[i];
    const Eigen::Vector3d n = planes[static_cast<std::size_t>(p.group)].head<3>().normalized();
    const Eigen::Vector3d arm = p.local_from_body_rotation * (body_from_lidar * p.point_in_lidar_m);
    const Eigen::Vector3d lever = arm.cross(n);  // d (n . x) / d phi
    const double s2 = n.cwiseAbs2().dot(position_var) + lever.cwiseAbs2().dot(rotation_var);
    if (s2 > 0) weights[i] = (r2 + s2) / (r2 + m * s2);
  }
  return weights;
}

std::vector<double> PointWeights(const std::vector<SolverPoint>& points,
                                 const std::vector<Eigen::Vector4d>& planes,
                                 const Extrinsics& extrinsics, const SolverOptions& options) {
  std::vector<double> weights =
      options.record_noise_weighting
          ? RecordNoiseWeights(points, planes, extrinsics, options.record_noise)
          : std::vector<double>(points.size(), 1.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    Require(std::isfinite(points[i].weight) && points[i].weight > 0,
            "solver: a point's weight must be finite and > 0");
    weights[i] *= points[i].weight;
  }
  return weights;
}

}  // namespace boresight::detail
