#pragma once
// Georeferenced LAS strips as a flight's LiDAR source (manifest lidar.format: las): each
// point is taken back to the sensor frame through the trajectory and the extrinsics the strips
// were made with (inverse georeferencing), inverting the georeferencing equation of
// core/segmentation/line_cloud.h:
//   p_local = local_from_body(t + production offset) * body_from_lidar * p_lidar
//   p_lidar = body_from_lidar^-1 * local_from_body(t + production offset)^-1 * p_local
// with p_local from the file's CRS (core/geometry/crs.h, CachedSmoothMap) and t the point's GPS
// time as GPS seconds of week (adjusted standard GPS time is converted). The points keep their LAS
// time (the flight load then adds time.lidar_time_offset_s, as for a pcap).
//
// Files are read in the order of their first point's time, each in its record order. Laser
// ids are recovered from the sensor-frame elevation for a Velodyne model (nearest factory
// vertical angle), else 0. LAS intensity (16 bit) becomes intensity / 256.
//
// Errors (boresight::Error naming the file): every LasReader error; no CRS and no manifest
// crs, an unsupported CRS, or a manifest crs that contradicts the file's; no GPS time; a time
// type that contradicts the global encoding or the trajectory (week seconds vs adjusted
// standard GPS time); a point outside the trajectory's span or in one of its gaps.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/flight/las_reader.h"
#include "core/geometry/crs.h"
#include "core/geometry/pose.h"
#include "core/lidar/lidar_reader.h"
#include "core/nav/trajectory.h"

namespace boresight {

struct LasSourceOptions {
  std::vector<std::string> paths;  // one or more LAS strips
  std::string crs;                 // "EPSG:NNNNN" for files without a CRS; empty = none
  Rigid3d production_body_from_lidar;
  double production_lidar_time_offset_s = 0.0;  // pose at LAS time + this, s
  std::string model = "other";                  // a Velodyne model recovers laser ids
  double min_range_m = 0.5;                     // sensor-frame range filter, m
  double max_range_m = 200.0;
};

// How well the inverse georeferencing agrees, over the points read so far.
struct InverseGeoreferencingStats {
  std::uint64_t points = 0;
  std::uint64_t points_outside_range = 0;                           // dropped by the range filter
  double min_range_m = 0.0, mean_range_m = 0.0, max_range_m = 0.0;  // sensor frame
  // Across-track angle of the recovered beam in the body frame, atan2(y, z) (0 at nadir,
  // positive to the right), against the LAS scan-angle field: mean and rms of
  // (field - recovered), deg, over the points whose field is not 0.
  std::uint64_t scan_angle_points = 0;
  double scan_angle_mean_difference_deg = 0.0;
  double scan_angle_rms_difference_deg = 0.0;
  double recovered_scan_angle_min_deg = 0.0, recovered_scan_angle_max_deg = 0.0;
  std::string BriefReport() const;
};

class LasLidarReader : public LidarReader {
 public:
  // Opens every file and checks headers, CRS and time type. The trajectory must outlive the
  // reader. Throws Error.
  LasLidarReader(const LasSourceOptions& options, const Trajectory& trajectory);
  ~LasLidarReader() override;

  bool ReadBatch(LidarPoints* batch) override;
  double FractionRead() const override;
  const LidarReadStats& stats() const override { return stats_; }
  const InverseGeoreferencingStats& georeferencing() const { return georeferencing_; }

 private:
  struct Strip;
  void UpdateStats();

  LasSourceOptions options_;
  const Trajectory& trajectory_;
  Trajectory::Cursor cursor_;
  Rigid3d lidar_from_body_;
  std::vector<std::unique_ptr<Strip>> strips_;  // in time order
  std::size_t current_ = 0;
  std::uint64_t total_points_ = 0;
  std::uint64_t points_done_ = 0;
  // Velodyne model: laser ids sorted by factory elevation, and the sines of the elevations
  // half-way between neighbours (empty: ids are 0).
  std::vector<std::uint8_t> laser_by_elevation_;
  std::vector<double> laser_sine_boundaries_;
  std::vector<LasPoint> las_batch_;
  LidarReadStats stats_;
  InverseGeoreferencingStats georeferencing_;
  double range_sum_m_ = 0.0;
  double angle_difference_sum_ = 0.0, angle_difference_square_sum_ = 0.0;
};

}  // namespace boresight
