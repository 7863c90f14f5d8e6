#pragma once
// A small in-memory synthetic flight with known truth, for the engine's tests: planar
// rectangles (ground, walls, sloped roofs), straight flight lines with a constant attitude, and
// a rotating 16-beam scanner ray-cast against the rectangles with Gaussian range noise.
// Produces LineClouds (posed raw points) directly, plus the index of the surface each point
// hit (the true association).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "core/geometry/pose.h"
#include "core/segmentation/line_cloud.h"

namespace boresight::testing {

struct Rectangle {
  Eigen::Vector3d corner;  // local ENU, m
  Eigen::Vector3d edge_u;  // full-length edges, m
  Eigen::Vector3d edge_v;
  Eigen::Vector3d Normal() const { return edge_u.cross(edge_v).normalized(); }
  double Offset() const { return Normal().dot(corner); }
};

struct LineSpec {
  Eigen::Vector3d start_in_local_m;
  double heading_deg = 0;  // true heading, from north clockwise
  double speed_mps = 5;
  double duration_s = 12;
  double pitch_deg = 0;
  double roll_deg = 0;
};

struct SyntheticFlightSpec {
  std::vector<Rectangle> surfaces;
  std::vector<LineSpec> lines;
  Extrinsics truth;
  double scan_rate_hz = 10;
  double azimuth_step_deg = 1.0;
  double range_noise_m = 0.01;
  double max_range_m = 120;
  unsigned seed = 1;
};

struct SyntheticFlight {
  std::vector<LineCloud> clouds;
  std::vector<std::vector<int>> surface_of_point;  // per line, per point
};

// ENU local_from_body for a level-frame attitude: R_local_from_nav * R_nav_from_body.
inline Rigid3d LocalFromBodyPose(const Eigen::Vector3d& position, double roll_deg, double pitch_deg,
                                 double heading_deg) {
  Eigen::Matrix3d enu_from_ned;
  enu_from_ned << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  Rigid3d pose;
  pose.rotation = enu_from_ned * NavFromBodyRotation(DegToRad(roll_deg), DegToRad(pitch_deg),
                                                     DegToRad(heading_deg));
  pose.translation = position;
  return pose;
}

inline SyntheticFlight MakeSyntheticFlight(const SyntheticFlightSpec& spec) {
  SyntheticFlight out;
  std::mt19937 rng(spec.seed);
  std::normal_distribution<double> noise(0.0, spec.range_noise_m);
  const Rigid3d body_from_lidar = spec.truth.ToBodyFromLidar();
  int line_id = 0;
  double t0 = 100000.0;
  for (const LineSpec& ls : spec.lines) {
    LineCloud cloud;
    cloud.line.id = line_id;
    cloud.line.begin_time_gps_sow = t0;
    cloud.line.end_time_gps_sow = t0 + ls.duration_s;
    cloud.line.heading_deg = ls.heading_deg;
    cloud.line.height_m = ls.start_in_local_m.z();
    std::vector<int> surface_of_point;
    const Eigen::Vector3d dir(std::sin(DegToRad(ls.heading_deg)),
                              std::cos(DegToRad(ls.heading_deg)), 0);
    const int steps_per_rev = static_cast<int>(std::round(360.0 / spec.azimuth_step_deg));
    const double dt = 1.0 / (spec.scan_rate_hz * steps_per_rev);
    const int total = static_cast<int>(ls.duration_s / dt);
    for (int k = 0; k < total; ++k) {
      const double t = k * dt;
      const double az = DegToRad(spec.azimuth_step_deg * (k % steps_per_rev));
      const Rigid3d local_from_body = LocalFromBodyPose(
          ls.start_in_local_m + dir * ls.speed_mps * t, ls.roll_deg, ls.pitch_deg, ls.heading_deg);
      const Rigid3d local_from_lidar = local_from_body * body_from_lidar;
      for (int beam = 0; beam < 16; ++beam) {
        const double el = DegToRad(-15.0 + 2.0 * beam);
        // Velodyne: azimuth clockwise from +y, x right, z up.
        const Eigen::Vector3d ray_in_lidar(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az),
                                           std::sin(el));
        const Eigen::Vector3d o = local_from_lidar.translation;
        const Eigen::Vector3d d = local_from_lidar.rotation * ray_in_lidar;
        double best = spec.max_range_m;
        int hit = -1;
        for (int s = 0; s < static_cast<int>(spec.surfaces.size()); ++s) {
          const Rectangle& r = spec.surfaces[s];
          const Eigen::Vector3d n = r.Normal();
          const double den = n.dot(d);
          if (std::abs(den) < 1e-9) continue;
          const double range = n.dot(r.corner - o) / den;
          if (range <= 1.0 || range >= best) continue;
          const Eigen::Vector3d x = o + range * d - r.corner;
          const double a = x.dot(r.edge_u) / r.edge_u.squaredNorm();
          const double b = x.dot(r.edge_v) / r.edge_v.squaredNorm();
          if (a < 0 || a > 1 || b < 0 || b > 1) continue;
          best = range;
          hit = s;
        }
        if (hit < 0) continue;
        const double measured = best + noise(rng);
        PosedPoint p;
        p.local_from_body_rotation = Eigen::Quaterniond(local_from_body.rotation);
        p.local_from_body_translation_m = local_from_body.translation;
        p.point_in_lidar_m = (ray_in_lidar * measured).cast<float>();
        p.time_since_line_start_s = static_cast<float>(t);
        p.laser_id = static_cast<std::uint8_t>(beam);
        cloud.points.push_back(p);
        surface_of_point.push_back(hit);
      }
    }
    cloud.raw_point_count = cloud.points.size();
    cloud.line.point_count = cloud.points.size();
    out.clouds.push_back(std::move(cloud));
    out.surface_of_point.push_back(std::move(surface_of_point));
    ++line_id;
    t0 += ls.duration_s + 30.0;
  }
  return out;
}

// A scene with ground, two walls meeting at a corner, two sloped roof faces and a second
// building's facade, flown by two opposite lines at two heights and a crossing line.
inline SyntheticFlightSpec RichSpec(unsigned seed) {
  SyntheticFlightSpec spec;
  spec.seed = seed;
  // Scan plane across the track (lidar x -> body y, lidar y -> body z): roll 90, yaw 90.
  spec.truth.roll_deg = 90.8;
  spec.truth.pitch_deg = -0.6;
  spec.truth.yaw_deg = 91.2;
  spec.truth.x_m = 0.12;
  spec.truth.y_m = -0.05;
  spec.truth.z_m = 0.20;
  using V = Eigen::Vector3d;
  spec.surfaces = {
      {V(-40, -40, 0), V(80, 0, 0), V(0, 80, 0)},   // ground
      {V(-10, -10, 0), V(0, 20, 0), V(0, 0, 12)},   // wall facing -x... (x = -10)
      {V(-10, -10, 0), V(20, 0, 0), V(0, 0, 12)},   // wall y = -10
      {V(10, -10, 12), V(0, 20, 0), V(-10, 0, 5)},  // roof face sloping up to -x
      {V(-10, 10, 12), V(0, -20, 0), V(10, 0, 5)},  // roof face sloping up to +x
      {V(20, 15, 0), V(0, 12, 0), V(0, 0, 15)},     // second building facade x = 20
      {V(20, 15, 15), V(12, 0, 0), V(0, 12, 0)},    // its flat roof
  };
  spec.lines = {
      {V(-5, -45, 45), 0.0, 6.0, 14.0, 3.0, 0.0},
      {V(5, 40, 45), 180.0, 6.0, 14.0, 3.0, 0.0},
      {V(-5, -45, 65), 0.0, 6.0, 14.0, 3.0, 0.0},
      {V(-45, 0, 55), 90.0, 6.0, 14.0, 3.0, 0.0},
  };
  return spec;
}

}  // namespace boresight::testing
