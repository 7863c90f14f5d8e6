#pragma once
// Solver inputs for the calibration tests, made from a synthetic flight with its true plane
// association, and a start perturbed from the truth.

#include <Eigen/Core>
#include <random>
#include <vector>

#include "core/calibration/extrinsics_solver.h"
#include "tests/core/calibration/synthetic_flight.h"

namespace boresight::testing {

// Solver input with the true association: every `stride`-th point, plane parameters from
// the true surfaces, slightly perturbed.
struct SolverInputs {
  std::vector<SolverPoint> points;
  std::vector<Eigen::Vector4d> planes;
};
inline SolverInputs InputFor(const SyntheticFlightSpec& spec, int stride) {
  const SyntheticFlight flight = MakeSyntheticFlight(spec);
  SolverInputs in;
  std::mt19937 rng(7);
  std::normal_distribution<double> small(0.0, 0.01);
  for (const auto& r : spec.surfaces) {
    Eigen::Vector3d n = r.Normal() + Eigen::Vector3d(small(rng), small(rng), small(rng));
    n.normalize();
    in.planes.push_back(Eigen::Vector4d(n.x(), n.y(), n.z(), n.dot(r.corner) + 0.1));
  }
  for (std::size_t l = 0; l < flight.clouds.size(); ++l) {
    const auto& cloud = flight.clouds[l];
    for (std::size_t i = 0; i < cloud.points.size(); i += stride) {
      const PosedPoint& p = cloud.points[i];
      SolverPoint sp;
      sp.point_in_lidar_m = p.point_in_lidar_m.cast<double>();
      sp.local_from_body_rotation = p.local_from_body_rotation.toRotationMatrix();
      sp.local_from_body_translation_m = p.local_from_body_translation_m;
      sp.group = flight.surface_of_point[l][i];
      sp.line_id = cloud.line.id;
      sp.time_s = p.time_since_line_start_s + 100.0 * l;
      in.points.push_back(sp);
    }
  }
  return in;
}

inline Extrinsics Perturbed(const Extrinsics& truth, double angle_deg, double lever_m) {
  Extrinsics e = truth;
  e.roll_deg -= angle_deg;
  e.pitch_deg += angle_deg;
  e.yaw_deg -= angle_deg;
  e.x_m -= lever_m;
  e.y_m += lever_m;
  e.z_m -= lever_m;
  return e;
}

}  // namespace boresight::testing
